// tampbt trajectories in C++: the `tj1:` encoding of the generated trees' `trajectory` ports.
//
// Header-only, C++17, no dependencies. The format is specified byte by byte in
// docs/generate.md ("Trajectory encoding (tj1)"); it mirrors tampbt.motion.trajectory
// (Trajectory.encode / Trajectory.decode in Python): decode(encode(t)) gives t bit for bit
// and encode(decode(s)) == s for every string tampbt writes.
//
// When BehaviorTree.CPP's headers are available (detected with __has_include, or forced with
// TAMPBT_WITH_BTCPP; switched off with TAMPBT_NO_BTCPP) this header also specialises
// BT::convertFromString<tampbt::Trajectory> and BT::toStr<tampbt::Trajectory>, so a node can
// declare `BT::InputPort<tampbt::Trajectory>("trajectory")` and call
// `getInput<tampbt::Trajectory>("trajectory")`. Include it after <behaviortree_cpp/bt_factory.h>
// or on its own: it includes <behaviortree_cpp/basic_types.h> itself.
#ifndef TAMPBT_TRAJECTORY_HPP
#define TAMPBT_TRAJECTORY_HPP

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tampbt
{

static_assert(std::numeric_limits<double>::is_iec559,
              "the tj1 encoding stores IEEE 754 binary64 numbers");

/// Prefix of every encoded trajectory of format version 1.
inline constexpr std::string_view kTrajectoryPrefix = "tj1:";

/// Positions of `joint_names` at non-decreasing `times` (s, from 0).
/// `positions[k][i]` is joint i at times[k]; motion is linear in joint space between samples.
struct Trajectory
{
  std::vector<std::string> joint_names;  ///< UTF-8, in the order of each position row
  std::vector<double> times;             ///< one per sample
  std::vector<std::vector<double>> positions;  ///< samples x joints

  /// Time of the last sample (s); 0 for an empty trajectory.
  double duration() const { return times.empty() ? 0.0 : times.back(); }

  /// First position (throws std::out_of_range when there is no sample).
  const std::vector<double>& start() const { return positions.at(0); }

  /// Last position (throws std::out_of_range when there is no sample).
  const std::vector<double>& end() const
  {
    if(positions.empty()) throw std::out_of_range("tampbt::Trajectory::end: no samples");
    return positions.back();
  }

  /// Position at time t: linear between samples, clamped to the ends (as numpy.interp).
  std::vector<double> sample(double t) const
  {
    if(times.empty()) throw std::out_of_range("tampbt::Trajectory::sample: no samples");
    if(std::isnan(t)) return std::vector<double>(joint_names.size(), t);
    if(t <= times.front()) return positions.front();
    if(t >= times.back()) return positions.back();
    // bisection for times[lo] <= t < times[hi]; written out rather than std::upper_bound,
    // whose sorted-range precondition a NaN time stamp (valid in the format) would break
    std::size_t lo = 0, hi = times.size() - 1;
    while(hi - lo > 1)
    {
      const std::size_t mid = lo + (hi - lo) / 2;
      (times[mid] <= t ? lo : hi) = mid;
    }
    const double span = times[hi] - times[lo];
    const double w = span > 0.0 ? (t - times[lo]) / span : 0.0;
    std::vector<double> out(joint_names.size());
    for(std::size_t i = 0; i < out.size(); i++)
      out[i] = positions[lo][i] + w * (positions[hi][i] - positions[lo][i]);
    return out;
  }

  /// Sum of Euclidean joint-space distances between consecutive samples.
  double path_length() const
  {
    double total = 0.0;
    for(std::size_t k = 1; k < positions.size(); k++)
    {
      double sq = 0.0;
      for(std::size_t i = 0; i < positions[k].size(); i++)
      {
        const double d = positions[k][i] - positions[k - 1][i];
        sq += d * d;
      }
      total += std::sqrt(sq);
    }
    return total;
  }

  /// The `tj1:` string (throws std::invalid_argument when the sizes do not fit the format).
  std::string encode() const;
};

namespace detail
{
inline constexpr char kBase64Alphabet[] =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

inline int base64Value(char c)
{
  if(c >= 'A' && c <= 'Z') return c - 'A';
  if(c >= 'a' && c <= 'z') return c - 'a' + 26;
  if(c >= '0' && c <= '9') return c - '0' + 52;
  if(c == '+') return 62;
  if(c == '/') return 63;
  return -1;
}

inline std::string describeChar(char c)
{
  const auto u = static_cast<unsigned char>(c);
  if(u >= 0x21 && u < 0x7f) return std::string("'") + c + "'";
  static const char hex[] = "0123456789abcdef";
  return std::string("byte 0x") + hex[u >> 4] + hex[u & 15];
}

inline std::uint64_t readLE(const std::vector<unsigned char>& data, std::size_t at, int bytes)
{
  std::uint64_t v = 0;
  for(int b = bytes - 1; b >= 0; b--) v = (v << 8) | data[at + static_cast<std::size_t>(b)];
  return v;
}

inline void writeLE(std::string& out, std::uint64_t v, int bytes)
{
  for(int b = 0; b < bytes; b++) out.push_back(static_cast<char>((v >> (8 * b)) & 0xff));
}

inline double readDouble(const std::vector<unsigned char>& data, std::size_t at)
{
  const std::uint64_t bits = readLE(data, at, 8);
  double d;
  std::memcpy(&d, &bits, sizeof d);  // bit copy: NaN payloads and -0.0 survive
  return d;
}

inline void writeDouble(std::string& out, double d)
{
  std::uint64_t bits;
  std::memcpy(&bits, &d, sizeof bits);
  writeLE(out, bits, 8);
}

/// Strict UTF-8 (what Python's bytes.decode("utf-8") accepts): no overlong forms, no
/// surrogates, nothing above U+10FFFF.
inline bool validUtf8(const unsigned char* s, std::size_t n)
{
  std::size_t i = 0;
  while(i < n)
  {
    const unsigned char c = s[i];
    std::size_t len = 0;
    unsigned char lo = 0x80, hi = 0xbf;  // allowed range of the second byte
    if(c < 0x80) { i++; continue; }
    if(c >= 0xc2 && c <= 0xdf) len = 2;
    else if(c == 0xe0) { len = 3; lo = 0xa0; }
    else if(c == 0xed) { len = 3; hi = 0x9f; }
    else if(c >= 0xe1 && c <= 0xef) len = 3;
    else if(c == 0xf0) { len = 4; lo = 0x90; }
    else if(c >= 0xf1 && c <= 0xf3) len = 4;
    else if(c == 0xf4) { len = 4; hi = 0x8f; }
    else return false;
    if(i + len > n) return false;
    if(s[i + 1] < lo || s[i + 1] > hi) return false;
    for(std::size_t k = 2; k < len; k++)
      if(s[i + k] < 0x80 || s[i + k] > 0xbf) return false;
    i += len;
  }
  return true;
}
}  // namespace detail

/// Standard base64 (RFC 4648 section 4, alphabet A-Z a-z 0-9 + /) with '=' padding.
inline std::string base64Encode(std::string_view bytes)
{
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for(; i + 3 <= bytes.size(); i += 3)
  {
    const std::uint32_t v = (std::uint32_t(static_cast<unsigned char>(bytes[i])) << 16) |
                            (std::uint32_t(static_cast<unsigned char>(bytes[i + 1])) << 8) |
                            std::uint32_t(static_cast<unsigned char>(bytes[i + 2]));
    for(int s = 18; s >= 0; s -= 6) out.push_back(detail::kBase64Alphabet[(v >> s) & 63]);
  }
  const std::size_t rest = bytes.size() - i;
  if(rest > 0)
  {
    std::uint32_t v = std::uint32_t(static_cast<unsigned char>(bytes[i])) << 16;
    if(rest == 2) v |= std::uint32_t(static_cast<unsigned char>(bytes[i + 1])) << 8;
    out.push_back(detail::kBase64Alphabet[(v >> 18) & 63]);
    out.push_back(detail::kBase64Alphabet[(v >> 12) & 63]);
    out.push_back(rest == 2 ? detail::kBase64Alphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

/// Inverse of base64Encode, strict: the length is a multiple of 4, only the alphabet, '='
/// only as the last one or two characters, and the unused bits before the padding are zero
/// (so every byte string has exactly one accepted text). Throws std::runtime_error.
inline std::vector<unsigned char> base64Decode(std::string_view text)
{
  if(text.size() % 4 != 0)
    throw std::runtime_error("invalid base64: length " + std::to_string(text.size()) +
                             " is not a multiple of 4");
  std::size_t pad = 0;
  if(!text.empty() && text.back() == '=') pad = text[text.size() - 2] == '=' ? 2 : 1;
  std::vector<unsigned char> out;
  out.reserve(text.size() / 4 * 3);
  for(std::size_t q = 0; q < text.size(); q += 4)
  {
    const bool last = q + 4 == text.size();
    const std::size_t data_chars = last ? 4 - pad : 4;
    std::uint32_t v = 0;
    for(std::size_t k = 0; k < 4; k++)
    {
      const char c = text[q + k];
      int d = 0;
      if(k < data_chars)
      {
        d = detail::base64Value(c);
        if(d < 0)
          throw std::runtime_error("invalid base64: " + detail::describeChar(c) +
                                   " at offset " + std::to_string(q + k));
      }
      v = (v << 6) | static_cast<std::uint32_t>(d);
    }
    if(last && pad > 0 && (v & (pad == 1 ? 0xffu : 0xffffu)) != 0)
      throw std::runtime_error("invalid base64: non-zero bits before the '=' padding");
    out.push_back(static_cast<unsigned char>(v >> 16));
    if(data_chars > 2) out.push_back(static_cast<unsigned char>((v >> 8) & 0xff));
    if(data_chars > 3) out.push_back(static_cast<unsigned char>(v & 0xff));
  }
  return out;
}

/// Decode a `tj1:` string (see docs/generate.md). Throws std::runtime_error naming what is
/// wrong: the prefix, the base64 text, a length or count that does not match the data, a
/// joint name that is not UTF-8, or time stamps that decrease.
inline Trajectory decode(std::string_view text)
{
  if(text.substr(0, kTrajectoryPrefix.size()) != kTrajectoryPrefix)
  {
    const bool other_version = text.size() >= 4 && text.substr(0, 2) == "tj" && text[3] == ':';
    throw std::runtime_error(
        std::string("not an encoded trajectory (expected it to start with 'tj1:'") +
        (other_version ? ", got '" + std::string(text.substr(0, 4)) +
                             "': a format version this decoder does not know)"
                       : ")"));
  }
  const auto fail = [](const std::string& why) -> std::runtime_error {
    return std::runtime_error("corrupt encoded trajectory: " + why);
  };
  std::vector<unsigned char> data;
  try
  {
    data = base64Decode(text.substr(kTrajectoryPrefix.size()));
  }
  catch(const std::runtime_error& e)
  {
    throw fail(e.what());
  }
  if(data.size() < 6)
    throw fail(std::to_string(data.size()) + " bytes, too short for the 6-byte header");
  const auto n_joints = static_cast<std::size_t>(detail::readLE(data, 0, 2));
  const auto n_points = static_cast<std::size_t>(detail::readLE(data, 2, 4));
  Trajectory t;
  t.joint_names.reserve(n_joints);
  std::size_t offset = 6;
  for(std::size_t j = 0; j < n_joints; j++)
  {
    if(offset + 2 > data.size())
      throw fail("data ends in the length of joint name " + std::to_string(j) + " of " +
                 std::to_string(n_joints));
    const auto len = static_cast<std::size_t>(detail::readLE(data, offset, 2));
    offset += 2;
    if(offset + len > data.size())
      throw fail("data ends in joint name " + std::to_string(j) + " (" + std::to_string(len) +
                 " bytes announced)");
    if(!detail::validUtf8(data.data() + offset, len))
      throw fail("joint name " + std::to_string(j) + " is not valid UTF-8");
    t.joint_names.emplace_back(reinterpret_cast<const char*>(data.data() + offset), len);
    offset += len;
  }
  // 64-bit arithmetic: at most 8 * (2^32 - 1) * 2^16 bytes, no overflow; checked before
  // anything is allocated from the counts
  const std::uint64_t expected =
      offset + 8ull * std::uint64_t(n_points) * (1ull + std::uint64_t(n_joints));
  if(data.size() != expected)
    throw fail(std::to_string(data.size()) + " bytes, expected " + std::to_string(expected) +
               " for " + std::to_string(n_joints) + " joints and " + std::to_string(n_points) +
               " samples");
  t.times.resize(n_points);
  for(std::size_t k = 0; k < n_points; k++) t.times[k] = detail::readDouble(data, offset + 8 * k);
  offset += 8 * n_points;
  t.positions.assign(n_points, std::vector<double>(n_joints));
  for(std::size_t k = 0; k < n_points; k++)
    for(std::size_t i = 0; i < n_joints; i++)
      t.positions[k][i] = detail::readDouble(data, offset + 8 * (k * n_joints + i));
  for(std::size_t k = 1; k < n_points; k++)
    if(t.times[k] < t.times[k - 1])  // NaN compares false: accepted, as in Python
      throw fail("time stamps must not decrease (sample " + std::to_string(k) + ")");
  return t;
}

inline std::string Trajectory::encode() const
{
  if(joint_names.size() > 0xffff)
    throw std::invalid_argument("tampbt::Trajectory::encode: more than 65535 joints");
  if(times.size() > 0xffffffffull)
    throw std::invalid_argument("tampbt::Trajectory::encode: more than 2^32-1 samples");
  if(positions.size() != times.size())
    throw std::invalid_argument("tampbt::Trajectory::encode: " +
                                std::to_string(positions.size()) + " positions but " +
                                std::to_string(times.size()) + " time stamps");
  std::string raw;
  raw.reserve(6 + 8 * times.size() * (1 + joint_names.size()));
  detail::writeLE(raw, joint_names.size(), 2);
  detail::writeLE(raw, times.size(), 4);
  for(const auto& name : joint_names)
  {
    if(name.size() > 0xffff)
      throw std::invalid_argument("tampbt::Trajectory::encode: a joint name over 65535 bytes");
    detail::writeLE(raw, name.size(), 2);
    raw += name;
  }
  for(double v : times) detail::writeDouble(raw, v);
  for(const auto& row : positions)
  {
    if(row.size() != joint_names.size())
      throw std::invalid_argument("tampbt::Trajectory::encode: every position needs " +
                                  std::to_string(joint_names.size()) + " values");
    for(double v : row) detail::writeDouble(raw, v);
  }
  return std::string(kTrajectoryPrefix) + base64Encode(raw);
}

}  // namespace tampbt

#if !defined(TAMPBT_NO_BTCPP) && !defined(TAMPBT_WITH_BTCPP) && defined(__has_include)
#if __has_include(<behaviortree_cpp/basic_types.h>)
#define TAMPBT_WITH_BTCPP 1
#endif
#endif

#if defined(TAMPBT_WITH_BTCPP) && !defined(TAMPBT_NO_BTCPP)
#include <behaviortree_cpp/basic_types.h>

namespace BT
{
/// `trajectory="tj1:..."` port values -> tampbt::Trajectory (throws std::runtime_error).
template <>
[[nodiscard]] inline tampbt::Trajectory convertFromString<tampbt::Trajectory>(StringView str)
{
  return tampbt::decode(str);
}

/// tampbt::Trajectory -> its `tj1:` string (for loggers and string blackboard entries).
template <>
[[nodiscard]] inline std::string toStr<tampbt::Trajectory>(const tampbt::Trajectory& value)
{
  return value.encode();
}
}  // namespace BT
#endif

#endif  // TAMPBT_TRAJECTORY_HPP
