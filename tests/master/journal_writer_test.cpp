// JournalWriter: changes commit off the caller's thread in the order given and their
// continuations run on the caller's thread, in the same order, from drain(); a failing change
// hands its error to its continuation; stop() commits everything queued, and later changes are
// written on the caller's thread.
#include "journal_writer.h"
#include "journal_test_support.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace slabfarm::master {
namespace {

using namespace std::chrono_literals;


TEST(JournalWriter, CommitsOffTheCallersThreadInOrderAndReportsBackOnIt) {
  Result<std::unique_ptr<JobJournal>> journal = JobJournal::open(journalScratch("writer_order"));
  ASSERT_TRUE(journal.ok()) << journal.status().message();
  JournalWriter writer(*journal.value());
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<std::thread::id> wroteOn;
  std::vector<std::string> order;
  std::vector<Status> statuses;
  for (const std::string id : {"j1", "j2", "j1"}) {  // the second j1 is refused by the database
    writer.submit(
        [&, id](JobJournal& j) {
          wroteOn.push_back(std::this_thread::get_id());
          return j.addJob(id, submitTo("/out/" + id + ".psd"));
        },
        [&, id](const Status& st) {
          EXPECT_EQ(std::this_thread::get_id(), caller);
          order.push_back(id);
          statuses.push_back(st);
        });
  }
  for (int i = 0; i < 1000 && order.size() < 3; ++i) {
    writer.drain();
    if (order.size() < 3) std::this_thread::sleep_for(2ms);
  }
  ASSERT_EQ(order, (std::vector<std::string>{"j1", "j2", "j1"}));
  EXPECT_TRUE(statuses[0].isOk()) << statuses[0].message();
  EXPECT_TRUE(statuses[1].isOk()) << statuses[1].message();
  EXPECT_FALSE(statuses[2].isOk()) << "a second row for j1";
  EXPECT_EQ(writer.pending(), 0u);
  for (const std::thread::id& t : wroteOn) EXPECT_NE(t, caller);
  writer.stop();
  Result<JournalContents> c = journal.value()->load();
  ASSERT_TRUE(c.ok()) << c.status().message();
  ASSERT_EQ(c.value().jobs.size(), 2u);
  EXPECT_EQ(c.value().jobs[1].submit.output_pattern(), "/out/j2.psd");
}

TEST(JournalWriter, StopCommitsEveryQueuedChangeAndLaterOnesAreWrittenInline) {
  Result<std::unique_ptr<JobJournal>> journal = JobJournal::open(journalScratch("writer_stop"));
  ASSERT_TRUE(journal.ok()) << journal.status().message();
  JournalWriter writer(*journal.value());
  int committed = 0;
  for (int n = 1; n <= 20; ++n)
    writer.submit([n](JobJournal& j) { return j.addJob("j" + std::to_string(n), submitTo("/o.psd")); },
                  [&](const Status& st) { committed += st.isOk() ? 1 : 0; });
  writer.stop();
  writer.drain();
  EXPECT_EQ(committed, 20);
  const std::thread::id caller = std::this_thread::get_id();
  bool inline_ = false;
  writer.submit([&](JobJournal& j) {
    inline_ = std::this_thread::get_id() == caller;
    return j.jobEnded("j3", JournalJobState::kDone, "");
  });
  EXPECT_TRUE(inline_);
  writer.drain();
  Result<JournalContents> c = journal.value()->load();
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c.value().jobs.size(), 20u);
  EXPECT_EQ(c.value().jobs[2].state, JournalJobState::kDone);
}

}  // namespace
}  // namespace slabfarm::master
