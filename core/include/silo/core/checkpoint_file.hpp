// A versioned binary container for checkpoints and cached packings: named arrays (double,
// uint32, uint64, bytes) with a 64-bit FNV-1a checksum over everything before it. Files are
// written atomically, so a checkpoint on disk is always complete; Read() rejects a truncated
// file, a wrong magic or byte order, an unknown version or a bad checksum with a message that
// says which. Doubles are stored bit for bit, which is what makes a resumed run bit-identical.
//
// Layout (little-endian host order, checked by a byte-order mark):
//   "SILOCKPT" | u32 byte-order mark 0x01020304 | u32 version | u32 section count
//   sections: u32 name length | name | u8 type | u64 element count | raw elements
//   u64 FNV-1a checksum of all preceding bytes
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace silo {

class CheckpointFile {
 public:
  static constexpr std::uint32_t kVersion = 1;

  void PutDoubles(const std::string& name, std::span<const double> values);
  void PutU32(const std::string& name, std::span<const std::uint32_t> values);
  void PutU64(const std::string& name, std::span<const std::uint64_t> values);
  void PutString(const std::string& name, const std::string& value);
  void PutDouble(const std::string& name, double value) { PutDoubles(name, {&value, 1}); }

  bool Has(const std::string& name) const { return sections_.count(name) > 0; }
  void Remove(const std::string& name) { sections_.erase(name); }  ///< no-op if absent
  /// Each getter throws silo::Error naming the section if it is missing or of another type.
  std::vector<double> Doubles(const std::string& name) const;
  std::vector<std::uint32_t> U32(const std::string& name) const;
  std::vector<std::uint64_t> U64(const std::string& name) const;
  std::string String(const std::string& name) const;
  double Double(const std::string& name) const;

  /// The file it was read from ("" for one built in memory): named by content errors.
  const std::string& source() const { return source_; }

  std::string Serialize() const;
  static CheckpointFile Deserialize(const std::string& bytes, const std::string& source);
  void Write(const std::string& path) const;  ///< atomic
  static CheckpointFile Read(const std::string& path);

 private:
  enum class Type : std::uint8_t { kDouble = 1, kU32 = 2, kU64 = 3, kBytes = 4 };
  struct Section {
    Type type;
    std::size_t count;
    std::string data;
  };
  const Section& Get(const std::string& name, Type type) const;
  std::map<std::string, Section> sections_;
  std::string source_;
};

/// 64-bit FNV-1a hash of bytes (checksums, cache keys).
std::uint64_t Fnv1a64(std::string_view bytes, std::uint64_t seed = 0xcbf29ce484222325ULL);

}  // namespace silo
