// WriterSequences: order is judged per writer, and counts add up.
#include "sblimp/core/writer_sequences.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace sblimp::core {
namespace {

TEST(WriterSequences, GapsAreCountedPerWriterNotAcrossThem) {
  WriterSequences s;
  // Two writers far apart in their numbering: the agent counted
  // 2.9e9 missing samples here.
  EXPECT_EQ(s.Observe(1, 1), SequenceCheck::kNext);
  EXPECT_EQ(s.Observe(2, 3'000'000'000), SequenceCheck::kNext);
  EXPECT_EQ(s.Observe(1, 2), SequenceCheck::kNext);
  EXPECT_EQ(s.Observe(2, 3'000'000'001), SequenceCheck::kNext);
  EXPECT_EQ(s.counts().missing, 0u);
  EXPECT_EQ(s.Observe(1, 5), SequenceCheck::kAfterGap);
  EXPECT_EQ(s.counts().missing, 2u);
}

TEST(WriterSequences, DuplicatesAndReversalsAreTold) {
  WriterSequences s;
  ASSERT_EQ(s.Observe(7, 10), SequenceCheck::kNext);
  EXPECT_EQ(s.Observe(7, 10), SequenceCheck::kDuplicate);
  EXPECT_EQ(s.Observe(7, 9), SequenceCheck::kReversed);
  EXPECT_EQ(s.Observe(7, 11), SequenceCheck::kNext);
  EXPECT_EQ(s.counts().duplicates, 1u);
  EXPECT_EQ(s.counts().reversals, 1u);
  EXPECT_EQ(s.counts().missing, 0u);
}

TEST(WriterSequences, UnsetSequenceNumbersAreNotJudged) {
  WriterSequences s;
  EXPECT_EQ(s.Observe(1, 0), SequenceCheck::kNext);
  EXPECT_EQ(s.Observe(1, 0), SequenceCheck::kNext);
  EXPECT_EQ(s.counts().duplicates, 0u);
}

TEST(WriterSequences, ManyWritersEvictTheOneHeardLongestAgo) {
  WriterSequences s;
  for (std::uint64_t w = 1; w <= WriterSequences::kWriters; ++w) ASSERT_EQ(s.Observe(w, 1), SequenceCheck::kNext);
  ASSERT_EQ(s.Observe(1, 2), SequenceCheck::kNext);  // writer 1 heard again
  ASSERT_EQ(s.Observe(100, 1), SequenceCheck::kNext);  // evicts writer 2
  EXPECT_EQ(s.Observe(1, 3), SequenceCheck::kNext);    // still known
  EXPECT_EQ(s.Observe(2, 1), SequenceCheck::kNext);    // forgotten: a first sample again
}

TEST(WriterSequences, CountsSaturate) {
  WriterSequences s;
  ASSERT_EQ(s.Observe(1, 1), SequenceCheck::kNext);
  EXPECT_EQ(s.Observe(1, UINT64_MAX), SequenceCheck::kAfterGap);
  ASSERT_EQ(s.Observe(2, 1), SequenceCheck::kNext);
  EXPECT_EQ(s.Observe(2, UINT64_MAX), SequenceCheck::kAfterGap);
  EXPECT_EQ(s.counts().missing, UINT64_MAX);
}

}  // namespace
}  // namespace sblimp::core
