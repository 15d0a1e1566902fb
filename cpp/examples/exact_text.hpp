// Exact text of a decoded trajectory, for tests that compare with Python bit for bit: one
// line "joints=N samples=M names=H,H,... times=B,B,... positions=B,B,..." where H is a joint
// name's UTF-8 bytes in hex and B a double's IEEE 754 bit pattern as 16 hex digits
// (positions row by row). Shared by tick_main_xml.cpp and tests/decode_tool.cpp.
#ifndef TAMPBT_EXACT_TEXT_HPP
#define TAMPBT_EXACT_TEXT_HPP

#include <tampbt/trajectory.hpp>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

namespace tampbt_example
{
inline std::string hexBytes(const std::string& s)
{
  static const char hex[] = "0123456789abcdef";
  std::string out;
  for(unsigned char c : s)
  {
    out.push_back(hex[c >> 4]);
    out.push_back(hex[c & 15]);
  }
  return out;
}

inline std::string bits(double d)
{
  std::uint64_t b;
  std::memcpy(&b, &d, sizeof b);
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(b));
  return buf;
}

inline std::string exactText(const tampbt::Trajectory& t)
{
  std::string out = "joints=" + std::to_string(t.joint_names.size()) +
                    " samples=" + std::to_string(t.times.size()) + " names=";
  for(std::size_t i = 0; i < t.joint_names.size(); i++)
    out += (i ? "," : "") + hexBytes(t.joint_names[i]);
  out += " times=";
  for(std::size_t k = 0; k < t.times.size(); k++) out += (k ? "," : "") + bits(t.times[k]);
  out += " positions=";
  bool first = true;
  for(const auto& row : t.positions)
    for(double v : row)
    {
      out += (first ? "" : ",") + bits(v);
      first = false;
    }
  return out;
}
}  // namespace tampbt_example

#endif  // TAMPBT_EXACT_TEXT_HPP
