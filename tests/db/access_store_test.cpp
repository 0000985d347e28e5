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

TEST_F(AccessStoreTest, AUserUpdateIsOneTransactionAllOrNothing) {
  auto access = open();
  access.add_user("olga", "password1", Role::kOperator);
  access.add_session("olga-session", access.user("olga")->id, "csrf", 1e12);
  // A bad field refuses the whole update: the valid role is not written either.
  EXPECT_THROW(access.update_user("olga", {Role::kEngineer, true, "short"}), InvalidInput);
  EXPECT_THROW(access.update_user("olga", {Role::kMes, std::nullopt, std::nullopt}), InvalidInput);
  auto unchanged = access.user("olga");
  EXPECT_EQ(unchanged->role, Role::kOperator);
  EXPECT_FALSE(unchanged->locked);
  EXPECT_TRUE(access.check_password("olga", "password1"));
  EXPECT_TRUE(access.session_for_secret("olga-session", 0.0));

  const auto generation = access.generation();
  const db::User after = access.update_user("olga", {Role::kEngineer, true, "password2"});
  EXPECT_EQ(after.role, Role::kEngineer);
  EXPECT_TRUE(after.locked);
  EXPECT_GT(access.generation(), generation);
  const auto stored = access.user("olga");
  EXPECT_EQ(stored->role, Role::kEngineer);
  EXPECT_TRUE(stored->locked);
  EXPECT_EQ(stored->changed_utc, after.changed_utc);
  access.set_locked("olga", false);
  EXPECT_FALSE(access.check_password("olga", "password1"));
  EXPECT_TRUE(access.check_password("olga", "password2"));
  EXPECT_FALSE(access.session_for_secret("olga-session", 0.0));  // the new password ended it
  EXPECT_THROW(access.update_user("nobody", {Role::kViewer, std::nullopt, std::nullopt}), NotFound);
}

TEST_F(AccessStoreTest, TheLastActiveAdminCannotBeRemovedLockedOrDemoted) {
  auto access = open();
  access.add_user("root", "password1", Role::kAdmin);
  access.add_user("olga", "password1", Role::kOperator);
  EXPECT_THROW(access.remove_user("root"), StateError);
  EXPECT_THROW(access.set_locked("root", true), StateError);
  EXPECT_THROW(access.set_role("root", Role::kEngineer), StateError);
  EXPECT_THROW(access.update_user("root", {Role::kViewer, true, "password2"}), StateError);
  EXPECT_TRUE(access.check_password("root", "password1"));  // nothing of it was written
  EXPECT_EQ(access.user("root")->role, Role::kAdmin);
  // What keeps an admin active is allowed.
  access.set_password("root", "password2");
  access.set_locked("root", false);
  access.set_role("root", Role::kAdmin);
  access.remove_user("olga");

  // A locked admin does not count: with "ivan" locked, root is still the last.
  access.add_user("ivan", "password1", Role::kAdmin);
  access.set_locked("ivan", true);
  EXPECT_THROW(access.set_role("root", Role::kOperator), StateError);
  access.set_locked("ivan", false);
  access.set_role("root", Role::kOperator);  // ivan is left
  EXPECT_THROW(access.remove_user("ivan"), StateError);
  access.set_role("root", Role::kAdmin);
  access.remove_user("ivan");
  EXPECT_EQ(access.users().size(), 1u);
}

TEST_F(AccessStoreTest, CredentialsAreFoundByTheHashOfTheirSecret) {
  auto access = open();
  const auto [token, secret] = access.create_token("mes-line-3", Role::kMes);
  EXPECT_EQ(db::secret_hash(secret).size(), 64u);
  EXPECT_NE(db::secret_hash(secret), db::secret_hash(secret + "x"));
  EXPECT_EQ(access.token_for_hash(db::secret_hash(secret))->name, "mes-line-3");
  EXPECT_FALSE(access.token_for_hash(secret));  // the secret itself is not a key
  const auto olga = access.add_user("olga", "password1", Role::kOperator).id;
  access.add_session("cookie-secret", olga, "csrf", 1000.0);
  EXPECT_EQ(access.session_for_hash(db::secret_hash("cookie-secret"), 500.0)->user_id, olga);
  EXPECT_FALSE(access.session_for_hash(db::secret_hash("cookie-secret"), 1000.0));
  access.revoke_token("mes-line-3");
  EXPECT_FALSE(access.token_for_hash(db::secret_hash(secret)));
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
