// Test driver for cpp/include/tampbt/trajectory.hpp, built WITHOUT BehaviorTree.CPP (it also
// proves the header compiles on its own). Used by tests/test_cpp_decoder.py.
//   decode_tool selftest     built-in checks (base64 padding cases, errors, round trips)
//   decode_tool decode       one input string per stdin line -> one output line each:
//                            "ok <exact text> reencoded=<0|1>" or "error <message>"
#include <tampbt/trajectory.hpp>

#include "../examples/exact_text.hpp"

#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <string>

namespace
{
int g_checks = 0;
int g_failures = 0;

void check(bool ok, const std::string& what)
{
  g_checks++;
  if(!ok)
  {
    g_failures++;
    std::cout << "FAIL: " << what << "\n";
  }
}

std::string asText(const std::vector<unsigned char>& v) { return std::string(v.begin(), v.end()); }

// the message of the std::runtime_error fn throws, or "" when it does not throw
std::string errorOf(const std::function<void()>& fn)
{
  try
  {
    fn();
  }
  catch(const std::runtime_error& e)
  {
    return std::string(e.what()).empty() ? "(empty message)" : e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& needle)
{
  return s.find(needle) != std::string::npos;
}

void expectDecodeError(const std::string& text, const std::string& needle)
{
  const std::string msg = errorOf([&] { (void)tampbt::decode(text); });
  check(contains(msg, needle), "decode('" + text.substr(0, 40) + "') error '" + msg +
                                   "' should contain '" + needle + "'");
}

void selftest()
{
  // RFC 4648 section 10 test vectors: every padding case (0, 1 and 2 '=')
  const char* vectors[][2] = { { "", "" },         { "f", "Zg==" },         { "fo", "Zm8=" },
                               { "foo", "Zm9v" },  { "foob", "Zm9vYg==" }, { "fooba", "Zm9vYmE=" },
                               { "foobar", "Zm9vYmFy" } };
  for(const auto& v : vectors)
  {
    check(tampbt::base64Encode(v[0]) == v[1], std::string("encode ") + v[0]);
    check(asText(tampbt::base64Decode(v[1])) == v[0], std::string("decode ") + v[1]);
  }
  // every byte value and both bit halves of the alphabet survive a round trip
  std::string all;
  for(int c = 0; c < 256; c++) all.push_back(static_cast<char>(c));
  for(std::size_t n = 0; n <= all.size(); n += 37)
  {
    const std::string part = all.substr(0, n) + all.substr(all.size() - n);
    check(asText(tampbt::base64Decode(tampbt::base64Encode(part))) == part, "round trip");
  }
  // malformed base64
  const char* bad[][2] = { { "Zg=", "not a multiple of 4" },
                           { "Zg", "not a multiple of 4" },
                           { "Z===", "'=' at offset 1" },
                           { "====", "'=' at offset 0" },
                           { "Zg==Zg==", "'=' at offset 2" },
                           { "Zm9v!A==", "'!' at offset 4" },
                           { "Zm 9", "byte 0x20 at offset 2" },
                           { "Zh==", "non-zero bits" },
                           { "Zm9=", "non-zero bits" },
                           { "Zm-_", "'-' at offset 2" } };
  for(const auto& b : bad)
  {
    const std::string msg = errorOf([&] { (void)tampbt::base64Decode(b[0]); });
    check(contains(msg, b[1]), std::string("base64Decode('") + b[0] + "') error '" + msg +
                                   "' should contain '" + b[1] + "'");
  }

  // a trajectory with the awkward doubles and a non-ASCII name survives encode/decode
  tampbt::Trajectory t;
  t.joint_names = { "j1", "", "\xc3\xa9lbow" };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  t.times = { 0.0, 0.1, 0.1, 1e300 };
  t.positions = { { -0.0, 1.0, nan },
                  { std::numeric_limits<double>::denorm_min(), -1.5, 3.0 },
                  { std::numeric_limits<double>::infinity(), 0.0, 2.0 },
                  { 1.0 / 3.0, -std::numeric_limits<double>::max(), 4.0 } };
  const std::string s = t.encode();
  const tampbt::Trajectory back = tampbt::decode(s);
  check(back.joint_names == t.joint_names, "names round trip");
  check(tampbt_example::exactText(back) == tampbt_example::exactText(t), "bits round trip");
  check(back.encode() == s, "re-encoding gives the same string");
  check(std::signbit(back.positions[0][0]), "-0.0 keeps its sign");
  check(back.duration() == 1e300, "duration");

  tampbt::Trajectory line;
  line.joint_names = { "a", "b" };
  line.times = { 0.0, 1.0, 3.0 };
  line.positions = { { 0.0, 0.0 }, { 1.0, 2.0 }, { 1.0, 4.0 } };
  check(line.sample(0.5) == std::vector<double>({ 0.5, 1.0 }), "sample between samples");
  check(line.sample(2.0) == std::vector<double>({ 1.0, 3.0 }), "sample in the second span");
  check(line.sample(-1.0) == line.start() && line.sample(9.0) == line.end(), "clamped");
  check(line.path_length() == std::sqrt(5.0) + 2.0, "path length");
  check(std::isnan(line.sample(std::nan("")).at(1)), "sample(NaN) is NaN, as numpy.interp");
  tampbt::Trajectory odd = line;
  odd.times = { 0.0, 1.0, std::nan("") };  // accepted by the format (NaN is not compared)
  check(odd.sample(0.5).size() == 2 && odd.sample(2.0).size() == 2, "NaN time stamp, in range");
  // the empty trajectory is valid: 6 header bytes
  check(tampbt::Trajectory{}.encode() == "tj1:AAAAAAAA", "empty trajectory");
  check(tampbt::decode("tj1:AAAAAAAA").times.empty(), "empty trajectory decodes");

  // errors name what is wrong, never crash
  expectDecodeError("tj2:AAAAAAAA", "a format version this decoder does not know");
  expectDecodeError("AAAAAAAA", "expected it to start with 'tj1:'");
  expectDecodeError("", "expected it to start with 'tj1:'");
  expectDecodeError("tj1:", "0 bytes, too short for the 6-byte header");
  expectDecodeError("tj1:AQAA", "too short for the 6-byte header");
  expectDecodeError(s.substr(0, s.size() - 1),
                    "corrupt encoded trajectory: invalid base64: length");
  expectDecodeError(s.substr(0, s.size() - 4), "bytes, expected 148");
  // 1 joint announced, no name
  expectDecodeError("tj1:" + tampbt::base64Encode(std::string("\x01\0\0\0\0\0", 6)),
                    "data ends in the length of joint name 0 of 1");
  // a name of 5 bytes announced, 1 there
  expectDecodeError("tj1:" + tampbt::base64Encode(std::string("\x01\0\0\0\0\0\x05\0a", 9)),
                    "data ends in joint name 0 (5 bytes announced)");
  // 0xff is never UTF-8; an encoded surrogate (ED A0 80) is refused like Python does
  expectDecodeError("tj1:" + tampbt::base64Encode(std::string("\x01\0\0\0\0\0\x01\0\xff", 9)),
                    "joint name 0 is not valid UTF-8");
  expectDecodeError(
      "tj1:" + tampbt::base64Encode(std::string("\x01\0\0\0\0\0\x03\0\xed\xa0\x80", 11)),
      "joint name 0 is not valid UTF-8");
  // 4e9 samples announced in a short string: refused from the length, nothing allocated
  expectDecodeError("tj1:" + tampbt::base64Encode(std::string("\0\0\0\0\0\xee", 6)),
                    "expected 31943819270 for 0 joints and 3992977408 samples");
  tampbt::Trajectory backwards = line;
  backwards.times = { 0.0, 2.0, 1.0 };
  expectDecodeError(backwards.encode(), "time stamps must not decrease (sample 2)");
}
}  // namespace

int main(int argc, char** argv)
{
  const std::string mode = argc > 1 ? argv[1] : "";
  if(mode == "selftest")
  {
    selftest();
    std::cout << "selftest: " << g_checks - g_failures << " of " << g_checks
              << " checks passed\n";
    return g_failures == 0 ? 0 : 1;
  }
  if(mode == "decode")
  {
    std::string line;
    while(std::getline(std::cin, line))
    {
      try
      {
        const tampbt::Trajectory t = tampbt::decode(line);
        std::cout << "ok " << tampbt_example::exactText(t)
                  << " reencoded=" << (t.encode() == line ? 1 : 0) << "\n";
      }
      catch(const std::runtime_error& e)
      {
        std::cout << "error " << e.what() << "\n";
      }
    }
    return 0;
  }
  std::cerr << "usage: decode_tool selftest | decode  (strings on stdin, one a line)\n";
  return 2;
}
