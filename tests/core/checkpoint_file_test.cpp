// The checkpoint container: bit-exact round trips; truncated, corrupt and foreign files rejected.
#include "silo/core/checkpoint_file.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <limits>

#include "silo/core/error.hpp"

namespace silo {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / "silo_core_test" / name).string();
}

TEST(Checkpoint, RoundTripsBitForBit) {
  CheckpointFile f;
  const std::vector<double> x = {0.1, -0.0, 1e-300, std::numeric_limits<double>::denorm_min(),
                                 3.141592653589793};
  const std::vector<std::uint32_t> ids = {7, 3, 99};
  f.PutDoubles("x", x);
  f.PutU32("id", ids);
  f.PutU64("step", std::vector<std::uint64_t>{123456789012ULL});
  f.PutString("scene", "outlet = 0.02\n");
  f.PutDouble("time", 0.25);
  const std::string path = TempPath("a.ckpt");
  f.Write(path);
  const CheckpointFile g = CheckpointFile::Read(path);
  const auto y = g.Doubles("x");
  ASSERT_EQ(y.size(), x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    EXPECT_EQ(std::memcmp(&x[i], &y[i], sizeof(double)), 0);
  EXPECT_EQ(g.U32("id"), ids);
  EXPECT_EQ(g.U64("step")[0], 123456789012ULL);
  EXPECT_EQ(g.String("scene"), "outlet = 0.02\n");
  EXPECT_EQ(g.Double("time"), 0.25);
  EXPECT_THROW(g.Doubles("missing"), Error);
  EXPECT_THROW(g.U32("x"), Error);
}

TEST(Checkpoint, RejectsTruncationCorruptionAndForeignFiles) {
  CheckpointFile f;
  f.PutDoubles("x", std::vector<double>(100, 1.5));
  const std::string bytes = f.Serialize();
  for (std::size_t cut : {std::size_t(0), std::size_t(5), std::size_t(30), bytes.size() - 1})
    EXPECT_THROW(CheckpointFile::Deserialize(bytes.substr(0, cut), "t"), Error) << cut;
  std::string flipped = bytes;
  flipped[100] ^= 0x10;
  try {
    CheckpointFile::Deserialize(flipped, "t");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CheckpointFile::Deserialize("not a checkpoint at all", "t"), Error);
}

}  // namespace
}  // namespace silo
