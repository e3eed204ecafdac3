// ThreadTeam: every member runs each job once, the barrier orders memory, exceptions reach the
// caller, and a member that fell asleep (waited past its spin budget) still takes the next job.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bagnold/parallel.hpp"
#include "bagnold/thread_team.hpp"

using namespace bagnold;

TEST(ThreadTeam, EveryMemberRunsEachJobOnceOnItsOwnThread) {
  for (const int size : {1, 2, 3, 5}) {
    ThreadTeam team(size);
    ASSERT_EQ(team.size(), size);
    for (int job = 0; job < 1000; ++job) {
      std::vector<int> runs(static_cast<std::size_t>(size), 0);
      std::vector<std::thread::id> who(static_cast<std::size_t>(size));
      team.run([&](int t) {
        ++runs[t];
        who[t] = std::this_thread::get_id();
      });
      for (int t = 0; t < size; ++t) ASSERT_EQ(runs[t], 1) << "size " << size << " member " << t;
      EXPECT_EQ(who[0], std::this_thread::get_id()) << "member 0 is the caller";
      for (int t = 1; t < size; ++t)
        for (int s = 0; s < t; ++s) ASSERT_NE(who[t], who[s]) << "members " << s << " and " << t;
    }
  }
}

// Each member writes its slot, and after the barrier every member must read all the others'
// writes of this round (plain, non-atomic data: the barrier alone must order it). Many rounds
// back to back, so a barrier that let a member through early or reused a generation would be
// caught as a stale value.
TEST(ThreadTeam, BarrierMakesEveryMembersWritesVisibleToAll) {
  for (const int size : {2, 3}) {
    ThreadTeam team(size);
    const int rounds = 20000;
    std::vector<long> slot(static_cast<std::size_t>(size), -1);
    std::vector<long> stale(static_cast<std::size_t>(size), 0);
    team.run([&](int t) {
      for (long r = 0; r < rounds; ++r) {
        slot[t] = r;
        team.barrier();
        for (int s = 0; s < size; ++s) stale[t] += slot[s] != r;
        team.barrier();  // nobody writes round r + 1 before everyone has read round r
      }
    });
    for (int t = 0; t < size; ++t) EXPECT_EQ(stale[t], 0) << "size " << size << " member " << t;
  }
}

TEST(ThreadTeam, AnExceptionInAJobIsRethrownAndTheTeamStaysUsable) {
  ThreadTeam team(2);
  EXPECT_THROW(team.run([](int t) {
                 if (t == 1) throw std::runtime_error("member 1 failed");
               }),
               std::runtime_error);
  std::atomic<int> ran{0};
  team.run([&](int) { ++ran; });
  EXPECT_EQ(ran.load(), 2);
}

// Past kSpinMicroseconds a waiting member sleeps in std::atomic::wait; the next job must wake it.
TEST(ThreadTeam, ANestedJobIsRefusedWithAClearError) {
  ThreadTeam team(2);
  try {
    team.run([&](int t) {
      if (t == 0) team.run([](int) {});
    });
    FAIL() << "a nested run() must throw";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot nest"), std::string::npos) << e.what();
  }
  std::atomic<int> ran{0};
  team.run([&](int) { ++ran; });  // and the team still works
  EXPECT_EQ(ran.load(), 2);
}

TEST(ThreadTeam, MembersThatFellAsleepTakeTheNextJob) {
  ThreadTeam team(3);
  for (int job = 0; job < 20; ++job) {
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int>(20 * ThreadTeam::kSpinMicroseconds)));
    std::atomic<int> ran{0};
    team.run([&](int t) {
      if (t == 0) std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int>(4 * ThreadTeam::kSpinMicroseconds)));
      team.barrier();  // the others wait here past their budget too
      ++ran;
    });
    ASSERT_EQ(ran.load(), 3) << "job " << job;
  }
}

TEST(ThreadTeam, OnThreadsRunsInlineForOneThreadAndOnTheSharedTeamOtherwise) {
  std::thread::id seen;
  on_threads(1, [&](int t) {
    EXPECT_EQ(t, 0);
    seen = std::this_thread::get_id();
  });
  EXPECT_EQ(seen, std::this_thread::get_id());
  EXPECT_EQ(&thread_team(2), &thread_team(2));
  EXPECT_EQ(thread_team(4).size(), 4);
  std::vector<int> hit(4, 0);
  on_threads(4, [&](int t) { hit[t] = 1; });
  EXPECT_EQ(hit, std::vector<int>(4, 1));
}
