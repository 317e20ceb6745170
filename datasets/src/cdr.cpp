#include "wmrid/datasets/cdr.hpp"

#include <cstdio>
#include <cstring>
#include <utility>

namespace wmrid {
namespace {

constexpr std::size_t kHeader = 4;
constexpr std::uint32_t kMaxCount = 1u << 24;  // no ROS message the importer reads holds more

bool HostLittle() {
  const std::uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

void Swap(char* p, std::size_t n) {
  for (std::size_t i = 0; i < n / 2; ++i) std::swap(p[i], p[n - 1 - i]);
}

// Field lists of the flat types, in CDR order, each a name or a marker.
const char* const kVector3[] = {"x", "y", "z"};
const char* const kQuaternion[] = {"x", "y", "z", "w"};

void Vec(CdrReader& r, FlatMsg* m, const std::string& prefix, bool quaternion) {
  const std::size_t n = quaternion ? 4 : 3;
  for (std::size_t i = 0; i < n; ++i) m->fields[prefix + (quaternion ? kQuaternion[i] : kVector3[i])] = r.Float64();
}
void Vec(CdrWriter& w, const FlatMsg& m, const std::string& prefix, bool quaternion) {
  const std::size_t n = quaternion ? 4 : 3;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string k = prefix + (quaternion ? kQuaternion[i] : kVector3[i]);
    const auto it = m.fields.find(k);
    w.Float64(it != m.fields.end() ? it->second : (quaternion && i == 3 ? 1.0 : 0.0));
  }
}

}  // namespace

CdrReader::CdrReader(std::string_view data) : d_(data) {
  if (d_.size() < kHeader) throw CdrError("CDR: " + std::to_string(d_.size()) + " bytes, shorter than the 4-byte encapsulation header");
  const auto b0 = static_cast<unsigned char>(d_[0]), b1 = static_cast<unsigned char>(d_[1]);
  if (b0 != 0 || b1 > 1) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "CDR: encapsulation 0x%02x%02x is not CDR_BE (0x0000) or CDR_LE (0x0001)", b0, b1);
    throw CdrError(buf);
  }
  little_ = b1 == 1;
}

void CdrReader::Align(std::size_t n) {
  const std::size_t rel = pos_ - kHeader;
  pos_ += (n - rel % n) % n;
}

const char* CdrReader::Take(std::size_t n) {
  if (pos_ > d_.size() || d_.size() - pos_ < n) {
    throw CdrError("CDR: message ends at byte " + std::to_string(d_.size()) + ", " + std::to_string(n) +
                   " more bytes needed at byte " + std::to_string(pos_));
  }
  const char* p = d_.data() + pos_;
  pos_ += n;
  return p;
}

std::uint32_t CdrReader::Uint32() {
  Align(4);
  char b[4];
  std::memcpy(b, Take(4), 4);
  if (little_ != HostLittle()) Swap(b, 4);
  std::uint32_t v;
  std::memcpy(&v, b, 4);
  return v;
}

std::int32_t CdrReader::Int32() {
  const std::uint32_t u = Uint32();
  std::int32_t v;
  std::memcpy(&v, &u, 4);
  return v;
}

double CdrReader::Float64() {
  Align(8);
  char b[8];
  std::memcpy(b, Take(8), 8);
  if (little_ != HostLittle()) Swap(b, 8);
  double v;
  std::memcpy(&v, b, 8);
  return v;
}

std::uint32_t CdrReader::Count(std::size_t element_size) {
  const std::size_t at = pos_;
  const std::uint32_t n = Uint32();
  if (n > kMaxCount || (element_size > 0 && n * element_size > d_.size())) {
    throw CdrError("CDR: sequence length " + std::to_string(n) + " at byte " + std::to_string(at) +
                   " exceeds the message (" + std::to_string(d_.size()) + " bytes)");
  }
  return n;
}

std::string CdrReader::String() {
  const std::size_t at = pos_;
  const std::uint32_t n = Count(1);
  if (n == 0) return {};  // some writers omit the NUL of an empty string
  const char* p = Take(n);
  if (p[n - 1] != '\0') throw CdrError("CDR: string at byte " + std::to_string(at) + " does not end in NUL");
  return std::string(p, n - 1);
}

std::vector<std::string> CdrReader::StringSequence() {
  const std::uint32_t n = Count(4);
  std::vector<std::string> v;
  v.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i) v.push_back(String());
  return v;
}

std::vector<double> CdrReader::Float64Sequence() {
  const std::uint32_t n = Count(8);
  std::vector<double> v(n);
  for (auto& x : v) x = Float64();
  return v;
}

void CdrReader::SkipFloat64(std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) Float64();
}

CdrWriter::CdrWriter(bool little_endian) : little_(little_endian) {
  out_ = std::string("\x00", 1) + (little_ ? '\x01' : '\x00') + std::string(2, '\0');
}
void CdrWriter::Align(std::size_t n) {
  const std::size_t rel = out_.size() - kHeader;
  out_.append((n - rel % n) % n, '\0');
}
void CdrWriter::Put(const void* p, std::size_t n) {
  char b[8];
  std::memcpy(b, p, n);
  if (little_ != HostLittle()) Swap(b, n);
  out_.append(b, n);
}
void CdrWriter::Uint32(std::uint32_t v) {
  Align(4);
  Put(&v, 4);
}
void CdrWriter::Int32(std::int32_t v) {
  Align(4);
  Put(&v, 4);
}
void CdrWriter::Float64(double v) {
  Align(8);
  Put(&v, 8);
}
void CdrWriter::String(const std::string& s) {
  Uint32(static_cast<std::uint32_t>(s.size() + 1));
  out_ += s;
  out_ += '\0';
}
void CdrWriter::StringSequence(const std::vector<std::string>& v) {
  Uint32(static_cast<std::uint32_t>(v.size()));
  for (const auto& s : v) String(s);
}
void CdrWriter::Float64Sequence(const std::vector<double>& v) {
  Uint32(static_cast<std::uint32_t>(v.size()));
  Float64Array(v);
}
void CdrWriter::Float64Array(const std::vector<double>& v) {
  for (double x : v) Float64(x);
}

bool IsSupportedRosType(const std::string& type) {
  return type == "sensor_msgs/msg/JointState" || type == "geometry_msgs/msg/Twist" ||
         type == "geometry_msgs/msg/TwistStamped" || type == "nav_msgs/msg/Odometry" || type == "sensor_msgs/msg/Imu";
}

JointStateMsg DecodeJointState(std::string_view cdr) {
  CdrReader r(cdr);
  JointStateMsg m;
  m.stamp.sec = r.Int32();
  m.stamp.nanosec = r.Uint32();
  m.frame_id = r.String();
  m.name = r.StringSequence();
  m.position = r.Float64Sequence();
  m.velocity = r.Float64Sequence();
  m.effort = r.Float64Sequence();
  return m;
}

FlatMsg DecodeFlat(const std::string& type, std::string_view cdr) {
  CdrReader r(cdr);
  FlatMsg m;
  const auto header = [&] {
    m.has_stamp = true;
    m.stamp.sec = r.Int32();
    m.stamp.nanosec = r.Uint32();
    r.String();  // frame_id
  };
  if (type == "geometry_msgs/msg/Twist") {
    Vec(r, &m, "linear.", false);
    Vec(r, &m, "angular.", false);
  } else if (type == "geometry_msgs/msg/TwistStamped") {
    header();
    Vec(r, &m, "linear.", false);
    Vec(r, &m, "angular.", false);
  } else if (type == "nav_msgs/msg/Odometry") {
    header();
    r.String();  // child_frame_id
    Vec(r, &m, "pose.pose.position.", false);
    Vec(r, &m, "pose.pose.orientation.", true);
    r.SkipFloat64(36);
    Vec(r, &m, "twist.twist.linear.", false);
    Vec(r, &m, "twist.twist.angular.", false);
    r.SkipFloat64(36);
  } else if (type == "sensor_msgs/msg/Imu") {
    header();
    Vec(r, &m, "orientation.", true);
    r.SkipFloat64(9);
    Vec(r, &m, "angular_velocity.", false);
    r.SkipFloat64(9);
    Vec(r, &m, "linear_acceleration.", false);
    r.SkipFloat64(9);
  } else {
    throw std::invalid_argument("DecodeFlat: unsupported message type '" + type + "'");
  }
  return m;
}

std::string EncodeJointState(const JointStateMsg& m, bool little_endian) {
  CdrWriter w(little_endian);
  w.Int32(m.stamp.sec);
  w.Uint32(m.stamp.nanosec);
  w.String(m.frame_id);
  w.StringSequence(m.name);
  w.Float64Sequence(m.position);
  w.Float64Sequence(m.velocity);
  w.Float64Sequence(m.effort);
  return w.bytes();
}

std::string EncodeFlat(const std::string& type, const FlatMsg& m, bool little_endian) {
  CdrWriter w(little_endian);
  const auto header = [&] {
    w.Int32(m.stamp.sec);
    w.Uint32(m.stamp.nanosec);
    w.String("base_link");
  };
  const std::vector<double> cov36(36, 0.0), cov9(9, 0.0);
  if (type == "geometry_msgs/msg/Twist") {
    Vec(w, m, "linear.", false);
    Vec(w, m, "angular.", false);
  } else if (type == "geometry_msgs/msg/TwistStamped") {
    header();
    Vec(w, m, "linear.", false);
    Vec(w, m, "angular.", false);
  } else if (type == "nav_msgs/msg/Odometry") {
    header();
    w.String("base_link");
    Vec(w, m, "pose.pose.position.", false);
    Vec(w, m, "pose.pose.orientation.", true);
    w.Float64Array(cov36);
    Vec(w, m, "twist.twist.linear.", false);
    Vec(w, m, "twist.twist.angular.", false);
    w.Float64Array(cov36);
  } else if (type == "sensor_msgs/msg/Imu") {
    header();
    Vec(w, m, "orientation.", true);
    w.Float64Array(cov9);
    Vec(w, m, "angular_velocity.", false);
    w.Float64Array(cov9);
    Vec(w, m, "linear_acceleration.", false);
    w.Float64Array(cov9);
  } else {
    throw std::invalid_argument("EncodeFlat: unsupported message type '" + type + "'");
  }
  return w.bytes();
}

}  // namespace wmrid
