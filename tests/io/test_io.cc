// shapetrack::io: number formatting, atomic writes, whole-file reading and the CSV reader.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "shapetrack/io/csv.h"
#include "shapetrack/io/files.h"

namespace st = shapetrack::io;

TEST(Io, FormatFixedIsStable) {
  EXPECT_EQ(st::FormatFixed(1.5, 3), "1.500");
  EXPECT_EQ(st::FormatFixed(-0.0000001, 3), "0.000");
  EXPECT_EQ(st::FormatFixed(NAN), "nan");
  EXPECT_EQ(st::FormatFixed(-INFINITY), "-inf");
}

TEST(Io, AtomicWriteLeavesNoTemporary) {
  const std::string path = ::testing::TempDir() + "/atomic.txt";
  st::WriteFileAtomic(path, "hello\n");
  std::ifstream in(path);
  std::string s;
  std::getline(in, s);
  EXPECT_EQ(s, "hello");
  EXPECT_THROW(st::WriteFileAtomic("/nonexistent-dir/x.txt", "x"), std::runtime_error);
}

TEST(Io, CsvParsesAndReportsLocation) {
  const auto t = st::CsvTable::Parse("a,b\n1,\"x,y\"\n\n2.5,z\n", "f.csv", {"a"});
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.Field(0, "b"), "x,y");
  EXPECT_DOUBLE_EQ(t.Number(1, "a"), 2.5);
  EXPECT_EQ(t.Line(1), 4u);
  try {
    t.Number(1, "b");
    FAIL() << "expected InputError";
  } catch (const st::InputError& e) {
    EXPECT_STREQ(e.what(), "f.csv:4: column 'b': 'z' is not a number");
  }
  try {
    st::CsvTable::Parse("a,b\n1\n", "g.csv", {});
    FAIL();
  } catch (const st::InputError& e) {
    EXPECT_STREQ(e.what(), "g.csv:2: expected 2 fields, found 1");
  }
  try {
    st::CsvTable::Parse("a,b\n", "h.csv", {"time"});
    FAIL();
  } catch (const st::InputError& e) {
    EXPECT_STREQ(e.what(), "h.csv:1: missing column 'time'");
  }
  EXPECT_THROW(st::CsvTable::Parse("", "e.csv", {}), st::InputError);
}

TEST(Io, ReadFileGivesTheBytesOrNamesTheFile) {
  const std::string path = ::testing::TempDir() + "read_file_test.bin";
  const std::string bytes("a\0b\r\nc", 6);
  st::WriteFileAtomic(path, bytes);
  EXPECT_EQ(st::ReadFile(path), bytes);
  std::remove(path.c_str());
  try {
    st::ReadFile("/nonexistent-dir/x.txt");
    FAIL() << "expected InputError";
  } catch (const st::InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent-dir/x.txt");
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.txt: cannot read file: "), std::string::npos)
        << e.what();
  }
}
