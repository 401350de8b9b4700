// Records files: what is written reads back whole, and a file cut anywhere reads back up to its
// last whole record, says where it was cut, and can be appended to after the cut.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "rstar/records/records.hpp"

namespace rstar::records {
namespace {

namespace fs = std::filesystem;

RunRecord sample(int i) {
  RunRecord r;
  r.mutable_request()->set_map_id("rect/" + std::to_string(i));
  r.mutable_request()->set_algorithm("rstar");
  r.mutable_request()->set_variant("paper");
  r.mutable_request()->set_k(25);
  r.mutable_request()->set_delta(500);
  r.mutable_request()->set_m(100);
  r.mutable_request()->set_weight(3);
  r.mutable_request()->set_seed(static_cast<std::uint64_t>(i));
  r.mutable_request()->set_costs("10,14");
  r.set_status(i % 3 == 0 ? "timeout" : "ok");
  r.set_message(i % 3 == 0 ? "deadline reached" : "");
  r.mutable_telemetry()->set_cells(static_cast<std::uint64_t>(100 + i));
  r.mutable_telemetry()->set_time_us(1000 + i);
  r.mutable_telemetry()->set_length(512.5 + i);
  if (i % 2 == 0) r.set_queue_wait_us(7 * i);
  r.mutable_experiment()->set_key("k=25/rect/" + std::to_string(i) + "/paper/s1");
  r.mutable_experiment()->set_plan_index(static_cast<std::uint32_t>(i));
  return r;
}

class RecordsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    file_ = fs::temp_directory_path() /
            (std::string("rstar_records_") + info->name() + "_" + std::to_string(getpid()) + ".pb");
    fs::remove(file_);
  }
  void TearDown() override { fs::remove(file_); }

  /// Writes n records; returns the file size after the header and after each record.
  std::vector<std::uintmax_t> write(int n) {
    std::vector<std::uintmax_t> ends;
    RecordWriter w = RecordWriter::create(file_, make_header("experiment", "0.1.0", "test"));
    ends.push_back(fs::file_size(file_));
    for (int i = 0; i < n; ++i) {
      w.write(sample(i));
      ends.push_back(fs::file_size(file_));  // flushed: visible at once
    }
    EXPECT_EQ(w.records_written(), static_cast<std::uint64_t>(n));
    return ends;
  }

  fs::path file_;
};

TEST_F(RecordsTest, WhatIsWrittenReadsBackWhole) {
  const auto ends = write(5);
  const ReadResult r = read_records(file_);
  EXPECT_TRUE(r.complete);
  EXPECT_TRUE(r.problem.empty());
  EXPECT_EQ(r.valid_bytes, ends.back());
  EXPECT_EQ(r.header.format(), kFormat);
  EXPECT_EQ(r.header.format_version(), kFormatVersion);
  EXPECT_EQ(r.header.kind(), "experiment");
  EXPECT_EQ(r.header.tool_version(), "0.1.0");
  EXPECT_GT(r.header.created_unix_us(), 0);
  ASSERT_EQ(r.records.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(r.records[i].SerializeAsString(), sample(i).SerializeAsString()) << i;
  }
  EXPECT_TRUE(r.records[0].has_queue_wait_us());
  EXPECT_FALSE(r.records[1].has_queue_wait_us());
  EXPECT_FALSE(r.records[1].has_end_to_end_us());
}

TEST_F(RecordsTest, AHeaderAloneIsACompleteEmptyFile) {
  write(0);
  const ReadResult r = read_records(file_);
  EXPECT_TRUE(r.complete);
  EXPECT_TRUE(r.records.empty());
}

TEST_F(RecordsTest, ACutAnywhereInsideARecordReadsUpToTheRecordBefore) {
  const auto ends = write(4);
  const std::uintmax_t size = ends.back();
  // Every cut inside the third record (index 2): between ends[2] and ends[3].
  for (std::uintmax_t cut = ends[2] + 1; cut < ends[3]; ++cut) {
    write(4);
    fs::resize_file(file_, cut);
    const ReadResult r = read_records(file_);
    EXPECT_FALSE(r.complete) << cut;
    ASSERT_EQ(r.records.size(), 2u) << cut;
    EXPECT_EQ(r.valid_bytes, ends[2]) << cut;
    EXPECT_EQ(r.problem, "records file " + file_.string() + ": truncated after 2 records at byte " +
                             std::to_string(ends[2]) + " (of " + std::to_string(cut) + ")");
  }
  (void)size;
}

TEST_F(RecordsTest, ACutOnARecordBoundaryIsComplete) {
  const auto ends = write(4);
  fs::resize_file(file_, ends[2]);
  const ReadResult r = read_records(file_);
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.records.size(), 2u);
}

TEST_F(RecordsTest, AppendingCutsThePartialRecordFirst) {
  const auto ends = write(4);
  fs::resize_file(file_, ends[4] - 3);  // inside the fourth record (index 3)
  ReadResult r = read_records(file_);
  ASSERT_FALSE(r.complete);
  {
    RecordWriter w = RecordWriter::append(file_, r.valid_bytes);
    w.write(sample(3));
    w.write(sample(4));
  }
  r = read_records(file_);
  EXPECT_TRUE(r.complete) << r.problem;
  ASSERT_EQ(r.records.size(), 5u);
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(r.records[i].experiment().plan_index(), static_cast<std::uint32_t>(i));
}

TEST_F(RecordsTest, DamagedBytesStopTheReaderThere) {
  const auto ends = write(3);
  {
    // A length prefix that claims far more bytes than are left.
    std::fstream f(file_, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(ends[1]));
    const char huge[] = {'\xff', '\xff', '\x7f'};
    f.write(huge, sizeof huge);
  }
  const ReadResult r = read_records(file_);
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.records.size(), 1u);
  EXPECT_EQ(r.valid_bytes, ends[1]);
}

// Found by fuzz_records: a length prefix that is not a varint at all (more than ten bytes with the
// continuation bit) was refused without being consumed, so the reader took it for a clean end of
// file and called a damaged file complete.
TEST_F(RecordsTest, AMalformedLengthIsDamageNotTheEnd) {
  const auto ends = write(2);
  {
    std::ofstream out(file_, std::ios::binary | std::ios::app);
    out << std::string(12, '\xff') << "tail";
  }
  const ReadResult r = read_records(file_);
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.records.size(), 2u);
  EXPECT_EQ(r.valid_bytes, ends[2]);
  EXPECT_EQ(r.problem, "records file " + file_.string() + ": truncated after 2 records at byte " +
                           std::to_string(ends[2]) + " (of " + std::to_string(ends[2] + 16) + ")");
  // The same bytes in memory read the same.
  std::ifstream in(file_, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const ReadResult m = parse_records(bytes, "mem.pb");
  EXPECT_FALSE(m.complete);
  EXPECT_EQ(m.valid_bytes, ends[2]);
}

TEST_F(RecordsTest, FilesThatAreNotRecordsAreRefusedWithAReason) {
  auto message = [this] {
    try {
      (void)read_records(file_);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message().find("cannot open"), std::string::npos);
  std::ofstream(file_, std::ios::binary);
  EXPECT_NE(message().find("empty, no header"), std::string::npos);
  {
    FileHeader h = make_header("experiment", "x", "");
    h.set_format("something.else");
    std::ofstream out(file_, std::ios::binary);
    const std::string bytes = h.SerializeAsString();
    out.put(static_cast<char>(bytes.size()));
    out << bytes;
  }
  EXPECT_NE(message().find("not an rstar records file"), std::string::npos);
  {
    FileHeader h = make_header("experiment", "x", "");
    h.set_format_version(kFormatVersion + 1);
    RecordWriter::create(file_, h);
  }
  EXPECT_NE(message().find("newer than this reader"), std::string::npos);
}

}  // namespace
}  // namespace rstar::records
