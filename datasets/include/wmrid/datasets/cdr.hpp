// CDR (OMG Common Data Representation, the serialization ROS 2 uses through DDS) for the few
// message types the importer reads. Written from the DDS-XTypes / CORBA CDR rules as known to the
// author (no library): a 4-byte encapsulation header {0x00, 0x00 big endian | 0x01 little
// endian, 2 option bytes}, then the fields in declaration order, each primitive aligned to its
// own size (8 for float64) counted from the byte after the header; a string is a uint32 length
// that counts a terminating NUL, the bytes and the NUL; a sequence is a uint32 count, then its
// elements; a fixed array has no count. Only the classic (XCDR1) encapsulations 0x0000 and
// 0x0001 are read; XCDR2 (0x0006.., ROS 2 does not use it by default) is refused with a message.
//
// Message layouts (ROS 2 .msg definitions):
//   std_msgs/Header: builtin_interfaces/Time stamp {int32 sec, uint32 nanosec}, string frame_id
//   sensor_msgs/msg/JointState: Header, string[] name, float64[] position, velocity, effort
//   geometry_msgs/msg/Twist: Vector3 linear, Vector3 angular (Vector3: float64 x, y, z)
//   geometry_msgs/msg/TwistStamped: Header, Twist twist
//   nav_msgs/msg/Odometry: Header, string child_frame_id, PoseWithCovariance pose {Pose {Point
//     position, Quaternion orientation (x, y, z, w)}, float64[36]}, TwistWithCovariance twist
//     {Twist, float64[36]}
//   sensor_msgs/msg/Imu: Header, Quaternion orientation, float64[9], Vector3 angular_velocity,
//     float64[9], Vector3 linear_acceleration, float64[9]
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace wmrid {

// A malformed CDR buffer: what() says what and at which byte offset.
struct CdrError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class CdrReader {
 public:
  // Reads the encapsulation header; throws CdrError.
  explicit CdrReader(std::string_view data);
  bool little_endian() const { return little_; }
  std::int32_t Int32();
  std::uint32_t Uint32();
  double Float64();
  std::string String();
  std::vector<std::string> StringSequence();
  std::vector<double> Float64Sequence();
  void SkipFloat64(std::size_t count);  // a fixed array
  std::size_t offset() const { return pos_; }

 private:
  void Align(std::size_t n);
  const char* Take(std::size_t n);
  std::uint32_t Count(std::size_t element_size);
  std::string_view d_;
  std::size_t pos_ = 4;
  bool little_ = true;
};

class CdrWriter {
 public:
  explicit CdrWriter(bool little_endian = true);
  void Int32(std::int32_t v);
  void Uint32(std::uint32_t v);
  void Float64(double v);
  void String(const std::string& s);
  void StringSequence(const std::vector<std::string>& v);
  void Float64Sequence(const std::vector<double>& v);
  void Float64Array(const std::vector<double>& v);  // fixed size: no count
  const std::string& bytes() const { return out_; }

 private:
  void Align(std::size_t n);
  void Put(const void* p, std::size_t n);
  std::string out_;
  bool little_;
};

struct RosStamp {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  double seconds() const { return sec + nanosec * 1e-9; }
};

struct JointStateMsg {
  RosStamp stamp;
  std::string frame_id;
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
};

// A decoded message of one of the types above: the header stamp (when the type has one) and the
// named float64 fields: "linear.x" .. "angular.z" (Twist, TwistStamped), "pose.pose.position.x"
// .. "pose.pose.orientation.w", "twist.twist.linear.x" .. "twist.twist.angular.z" (Odometry),
// "orientation.x" .. "orientation.w", "angular_velocity.x" .., "linear_acceleration.x" .. (Imu).
struct FlatMsg {
  bool has_stamp = false;
  RosStamp stamp;
  std::map<std::string, double> fields;
};

// The ROS 2 types the importer reads ("sensor_msgs/msg/JointState", ...).
bool IsSupportedRosType(const std::string& type);
// Throw CdrError for a malformed buffer or std::invalid_argument for another type.
JointStateMsg DecodeJointState(std::string_view cdr);
FlatMsg DecodeFlat(const std::string& type, std::string_view cdr);

// Encoders of the same types, for tests and tools (little endian unless told).
std::string EncodeJointState(const JointStateMsg& m, bool little_endian = true);
// `fields` as in FlatMsg; absent fields are written as 0 (w of a quaternion as 1).
std::string EncodeFlat(const std::string& type, const FlatMsg& m, bool little_endian = true);

}  // namespace wmrid
