#include "pickcell/db/access_store.hpp"

#include <SQLiteCpp/Database.h>
#include <gtest/gtest.h>

#include "pickcell/core/errors.hpp"
#include "temp_dir_test.hpp"

namespace pickcell {
namespace {

using db::Role;

class AccessStoreTest : public test::TempDirTest {
 protected:
  db::AccessStore open() { return db::AccessStore(file("a.db"), db::PasswordCost::minimum()); }
};

TEST_F(AccessStoreTest, PasswordsAreCheckedAgainstArgon2idHashes) {
  auto access = open();
  access.add_user("olga", "correct horse", Role::kOperator);
  EXPECT_TRUE(access.check_password("olga", "correct horse"));
  EXPECT_FALSE(access.check_password("olga", "correct horsE"));
  EXPECT_FALSE(access.check_password("nobody", "correct horse"));
  SQLite::Database raw(file("a.db").string());
  const std::string hash = raw.execAndGet("SELECT password_hash FROM users").getString();
  EXPECT_EQ(hash.rfind("$argon2id$", 0), 0u) << hash;
  EXPECT_EQ(hash.find("correct horse"), std::string::npos);
}

TEST_F(AccessStoreTest, LockingRoleChangesAndRemovalTakeEffect) {
  auto access = open();
  access.add_user("olga", "password1", Role::kOperator);
  access.set_locked("olga", true);
  EXPECT_FALSE(access.check_password("olga", "password1"));
  access.set_locked("olga", false);
  access.set_role("olga", Role::kEngineer);
  EXPECT_EQ(access.check_password("olga", "password1")->role, Role::kEngineer);
  access.set_password("olga", "password2");
  EXPECT_FALSE(access.check_password("olga", "password1"));
  EXPECT_TRUE(access.check_password("olga", "password2"));
  access.remove_user("olga");
  EXPECT_FALSE(access.user("olga"));
  EXPECT_THROW(access.remove_user("olga"), NotFound);
  EXPECT_THROW(access.set_password("olga", "password3"), NotFound);
}

TEST_F(AccessStoreTest, BadNamesPasswordsRolesAndDuplicatesAreRefused) {
  auto access = open();
  EXPECT_THROW(access.add_user("", "password1", Role::kViewer), InvalidInput);
  EXPECT_THROW(access.add_user("a b", "password1", Role::kViewer), InvalidInput);
  EXPECT_THROW(access.add_user("olga", "short", Role::kViewer), InvalidInput);
  EXPECT_THROW(access.add_user("olga", "password1", Role::kMes), InvalidInput);
  EXPECT_THROW(db::role_from_string("root"), InvalidInput);
  access.add_user("olga", "password1", Role::kViewer);
  EXPECT_THROW(access.add_user("olga", "password2", Role::kAdmin), InvalidInput);
  EXPECT_EQ(access.user_count(), 1u);
}

TEST_F(AccessStoreTest, TokensAreKeptOnlyAsHashesAndCanBeRevoked) {
  auto access = open();
  const auto [token, secret] = access.create_token("mes-line-3", Role::kMes);
  EXPECT_EQ(secret.rfind("pct_", 0), 0u);
  EXPECT_EQ(access.token_for_secret(secret)->name, "mes-line-3");
  EXPECT_EQ(access.token_for_secret(secret)->role, Role::kMes);
  EXPECT_FALSE(access.token_for_secret(secret + "x"));
  SQLite::Database raw(file("a.db").string());
  EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM api_tokens WHERE token_hash LIKE '%" +
                           secret.substr(4, 16) + "%'")
                .getInt(),
            0);
  EXPECT_THROW(access.create_token("mes-line-3", Role::kMes), InvalidInput);
  access.revoke_token("mes-line-3");
  EXPECT_FALSE(access.token_for_secret(secret));
  EXPECT_THROW(access.revoke_token("mes-line-3"), NotFound);
  EXPECT_FALSE(access.tokens().front().revoked_utc.empty());
}

TEST_F(AccessStoreTest, SessionsAreStoredAsHashesUntilTheyExpireOrTheirUserGoes) {
  const std::string secret = "0123456789abcdef0123456789abcdef";
  std::int64_t olga = 0;
  {
    auto access = open();
    olga = access.add_user("olga", "operator-pw", Role::kOperator).id;
    access.add_session(secret, olga, "csrf-1", 1000.0);
    access.add_session("short-lived", olga, "csrf-2", 100.0);
  }
  auto access = open();  // another process, or the same server restarted
  const auto session = access.session_for_secret(secret, 500.0);
  ASSERT_TRUE(session);
  EXPECT_EQ(session->user_id, olga);
  EXPECT_EQ(session->csrf, "csrf-1");
  EXPECT_FALSE(access.session_for_secret(secret, 1000.0));  // expired by then
  EXPECT_FALSE(access.session_for_secret(secret + "x", 500.0));
  SQLite::Database raw(file("a.db").string());
  EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM sessions WHERE secret_hash LIKE '%" +
                           secret.substr(0, 12) + "%'")
                .getInt(),
            0);
  EXPECT_EQ(access.remove_expired_sessions(500.0), 1u);  // the short-lived one
  EXPECT_TRUE(access.session_for_secret(secret, 500.0));

  access.set_password("olga", "another-password");
  EXPECT_FALSE(access.session_for_secret(secret, 500.0));
  access.add_session(secret, olga, "csrf-3", 1000.0);
  access.remove_user("olga");
  EXPECT_FALSE(access.session_for_secret(secret, 500.0));
  EXPECT_EQ(raw.execAndGet("SELECT count(*) FROM sessions").getInt(), 0);
}

TEST_F(AccessStoreTest, AuditLogPagesNewestFirst) {
  auto access = open();
  for (int i = 0; i < 5; ++i)
    access.audit({0, "", "admin", "POST /x", std::to_string(i), "127.0.0.1", "200 ok"});
  const auto first = access.audit_log(std::nullopt, 3);
  ASSERT_EQ(first.size(), 3u);
  EXPECT_EQ(first[0].target, "4");
  EXPECT_FALSE(first[0].at_utc.empty());
  const auto rest = access.audit_log(first.back().id, 3);
  ASSERT_EQ(rest.size(), 2u);
  EXPECT_EQ(rest.back().target, "0");
}

}  // namespace
}  // namespace pickcell
