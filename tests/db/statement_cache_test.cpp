#include "../../db/src/statement_cache.hpp"

#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Exception.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <string>

#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

using db::CachedStatement;
using db::StatementCache;

class StatementCacheTest : public test::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    db_.emplace(file("cache.db").string(), SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
    db_->exec("PRAGMA journal_mode = WAL");
    db_->exec("CREATE TABLE t (v INTEGER UNIQUE)");
    db_->exec("INSERT INTO t (v) VALUES (1), (2), (3)");
    cache_.emplace(*db_);
  }
  void TearDown() override {
    cache_.reset();
    db_.reset();
    TempDirTest::TearDown();
  }
  /// Statements prepared on the connection and not finalized.
  int prepared() const {
    int n = 0;
    for (sqlite3_stmt* s = sqlite3_next_stmt(db_->getHandle(), nullptr); s != nullptr;
         s = sqlite3_next_stmt(db_->getHandle(), s))
      ++n;
    return n;
  }
  int count_rows() {
    CachedStatement count(*cache_, "SELECT count(*) FROM t");
    count.executeStep();
    return count.getColumn(0).getInt();
  }

  std::optional<SQLite::Database> db_;
  std::optional<StatementCache> cache_;
};

TEST_F(StatementCacheTest, ATextIsPreparedOnceAndReused) {
  for (int i = 0; i < 10; ++i) EXPECT_EQ(count_rows(), 3);
  EXPECT_EQ(prepared(), 1);
  EXPECT_EQ(cache_->idle(), 1u);
}

TEST_F(StatementCacheTest, ATextInUseGetsACopyOfItsOwn) {
  const std::string sql = "SELECT v FROM t ORDER BY v";
  CachedStatement outer(*cache_, sql);
  ASSERT_TRUE(outer.executeStep());
  EXPECT_EQ(outer.getColumn(0).getInt(), 1);
  {
    CachedStatement inner(*cache_, sql);
    int inner_rows = 0;
    while (inner.executeStep()) ++inner_rows;
    EXPECT_EQ(inner_rows, 3);
  }
  // The outer read goes on where it was.
  ASSERT_TRUE(outer.executeStep());
  EXPECT_EQ(outer.getColumn(0).getInt(), 2);
  EXPECT_EQ(prepared(), 2);
}

TEST_F(StatementCacheTest, AReadLeftPartWayHoldsNoSnapshot) {
  {
    CachedStatement read(*cache_, "SELECT v FROM t ORDER BY v");
    ASSERT_TRUE(read.executeStep());  // one row of three, then left
  }
  SQLite::Database other(file("cache.db").string(), SQLite::OPEN_READWRITE);
  other.exec("INSERT INTO t (v) VALUES (4)");
  // A statement still stepped would keep the connection's read transaction,
  // and every read on it would see the file as it was before the insert.
  EXPECT_EQ(db_->execAndGet("SELECT count(*) FROM t").getInt(), 4);
  for (sqlite3_stmt* s = sqlite3_next_stmt(db_->getHandle(), nullptr); s != nullptr;
       s = sqlite3_next_stmt(db_->getHandle(), s))
    EXPECT_EQ(sqlite3_stmt_busy(s), 0) << sqlite3_sql(s);
}

TEST_F(StatementCacheTest, BindingsEndWithTheirUse) {
  const std::string sql = "INSERT INTO t (v) VALUES (?)";
  {
    CachedStatement insert(*cache_, sql);
    insert.bind(1, 7);
    insert.exec();
  }
  {
    CachedStatement insert(*cache_, sql);
    insert.exec();  // nothing bound: NULL, not the 7 of the last use
  }
  EXPECT_EQ(db_->execAndGet("SELECT count(*) FROM t WHERE v = 7").getInt(), 1);
  EXPECT_EQ(db_->execAndGet("SELECT count(*) FROM t WHERE v IS NULL").getInt(), 1);
}

TEST_F(StatementCacheTest, AFailedStepLeavesTheStatementUsable) {
  const std::string sql = "INSERT INTO t (v) VALUES (?)";
  {
    CachedStatement insert(*cache_, sql);
    insert.bind(1, 1);  // taken: UNIQUE
    EXPECT_THROW(insert.exec(), SQLite::Exception);
  }
  CachedStatement insert(*cache_, sql);
  insert.bind(1, 9);
  EXPECT_EQ(insert.exec(), 1);
  EXPECT_EQ(prepared(), 1);
}

TEST_F(StatementCacheTest, PastItsLimitATextIsNotKept) {
  for (std::size_t i = 0; i < StatementCache::kMaxTexts + 5; ++i) {
    CachedStatement read(*cache_, "SELECT v + " + std::to_string(i) + " FROM t");
    ASSERT_TRUE(read.executeStep());
  }
  EXPECT_EQ(cache_->idle(), StatementCache::kMaxTexts);
  EXPECT_EQ(prepared(), static_cast<int>(StatementCache::kMaxTexts));
}

}  // namespace
}  // namespace pickcell
