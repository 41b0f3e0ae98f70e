#include "silo/core/checkpoint_file.hpp"

#include <cstring>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"

namespace silo {

namespace {

constexpr char kMagic[8] = {'S', 'I', 'L', 'O', 'C', 'K', 'P', 'T'};
constexpr std::uint32_t kByteOrderMark = 0x01020304u;

template <class T>
void Append(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

class Cursor {
 public:
  Cursor(const std::string& bytes, const std::string& source) : bytes_(bytes), source_(source) {}
  template <class T>
  T Take(const char* what) {
    T value;
    Need(sizeof(T), what);
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string TakeBytes(std::size_t n, const char* what) {
    Need(n, what);
    std::string s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::size_t position() const { return pos_; }

 private:
  void Need(std::size_t n, const char* what) const {
    if (pos_ + n > bytes_.size())
      throw Error("checkpoint '" + source_ + "' is truncated (while reading " + what + " at byte " +
                  std::to_string(pos_) + " of " + std::to_string(bytes_.size()) + ")");
  }
  const std::string& bytes_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

}  // namespace

std::uint64_t Fnv1a64(std::string_view bytes, std::uint64_t seed) {
  std::uint64_t h = seed;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

void CheckpointFile::PutDoubles(const std::string& name, std::span<const double> v) {
  sections_[name] = {Type::kDouble, v.size(),
                     std::string(reinterpret_cast<const char*>(v.data()), v.size_bytes())};
}
void CheckpointFile::PutU32(const std::string& name, std::span<const std::uint32_t> v) {
  sections_[name] = {Type::kU32, v.size(),
                     std::string(reinterpret_cast<const char*>(v.data()), v.size_bytes())};
}
void CheckpointFile::PutU64(const std::string& name, std::span<const std::uint64_t> v) {
  sections_[name] = {Type::kU64, v.size(),
                     std::string(reinterpret_cast<const char*>(v.data()), v.size_bytes())};
}
void CheckpointFile::PutString(const std::string& name, const std::string& value) {
  sections_[name] = {Type::kBytes, value.size(), value};
}

const CheckpointFile::Section& CheckpointFile::Get(const std::string& name, Type type) const {
  const auto it = sections_.find(name);
  if (it == sections_.end())
    throw Error("checkpoint '" + source_ + "' has no section '" + name + "'");
  if (it->second.type != type)
    throw Error("checkpoint '" + source_ + "': section '" + name + "' has another type");
  return it->second;
}

template <class T>
static std::vector<T> Unpack(const std::string& data, std::size_t count) {
  std::vector<T> out(count);
  if (count > 0) std::memcpy(out.data(), data.data(), count * sizeof(T));
  return out;
}

std::vector<double> CheckpointFile::Doubles(const std::string& name) const {
  const Section& s = Get(name, Type::kDouble);
  return Unpack<double>(s.data, s.count);
}
std::vector<std::uint32_t> CheckpointFile::U32(const std::string& name) const {
  const Section& s = Get(name, Type::kU32);
  return Unpack<std::uint32_t>(s.data, s.count);
}
std::vector<std::uint64_t> CheckpointFile::U64(const std::string& name) const {
  const Section& s = Get(name, Type::kU64);
  return Unpack<std::uint64_t>(s.data, s.count);
}
std::string CheckpointFile::String(const std::string& name) const {
  return Get(name, Type::kBytes).data;
}
double CheckpointFile::Double(const std::string& name) const {
  const auto v = Doubles(name);
  if (v.size() != 1) throw Error("checkpoint section '" + name + "' is not a single number");
  return v[0];
}

std::string CheckpointFile::Serialize() const {
  std::string out(kMagic, sizeof(kMagic));
  Append(out, kByteOrderMark);
  Append(out, kVersion);
  Append(out, static_cast<std::uint32_t>(sections_.size()));
  for (const auto& [name, s] : sections_) {
    Append(out, static_cast<std::uint32_t>(name.size()));
    out += name;
    Append(out, static_cast<std::uint8_t>(s.type));
    Append(out, static_cast<std::uint64_t>(s.count));
    out += s.data;
  }
  Append(out, Fnv1a64(out));
  return out;
}

CheckpointFile CheckpointFile::Deserialize(const std::string& bytes, const std::string& source) {
  Cursor c(bytes, source);
  if (c.TakeBytes(sizeof(kMagic), "magic") != std::string(kMagic, sizeof(kMagic)))
    throw Error("'" + source + "' is not a silo checkpoint (wrong magic)");
  if (c.Take<std::uint32_t>("byte-order mark") != kByteOrderMark)
    throw Error("checkpoint '" + source + "' was written with another byte order");
  const auto version = c.Take<std::uint32_t>("version");
  if (version != kVersion)
    throw Error("checkpoint '" + source + "' has version " + std::to_string(version) +
                "; this build reads version " + std::to_string(kVersion));
  const auto count = c.Take<std::uint32_t>("section count");
  CheckpointFile f;
  f.source_ = source;
  for (std::uint32_t k = 0; k < count; ++k) {
    const auto name_length = c.Take<std::uint32_t>("section name length");
    const std::string name = c.TakeBytes(name_length, "section name");
    const auto type = static_cast<Type>(c.Take<std::uint8_t>("section type"));
    const auto n = c.Take<std::uint64_t>("element count");
    std::size_t element = 0;
    switch (type) {
      case Type::kDouble:
        element = sizeof(double);
        break;
      case Type::kU32:
        element = sizeof(std::uint32_t);
        break;
      case Type::kU64:
        element = sizeof(std::uint64_t);
        break;
      case Type::kBytes:
        element = 1;
        break;
      default:
        throw Error("checkpoint '" + source + "': section '" + name + "' has an unknown type");
    }
    if (n > bytes.size() / element)
      throw Error("checkpoint '" + source + "' is truncated (section '" + name + "')");
    f.sections_[name] = {type, static_cast<std::size_t>(n),
                         c.TakeBytes(n * element, "section data")};
  }
  const std::size_t payload = c.position();
  const auto stored = c.Take<std::uint64_t>("checksum");
  if (stored != Fnv1a64(std::string_view(bytes.data(), payload)))
    throw Error("checkpoint '" + source + "' is corrupt (checksum mismatch)");
  if (c.position() != bytes.size())
    throw Error("checkpoint '" + source + "' has trailing bytes after the checksum");
  return f;
}

void CheckpointFile::Write(const std::string& path) const {
  WriteFileAtomically(path, Serialize());
}

CheckpointFile CheckpointFile::Read(const std::string& path) {
  return Deserialize(ReadFile(path), path);
}

}  // namespace silo
