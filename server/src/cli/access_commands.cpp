// `pickcell user add|list|passwd|remove` and `pickcell token create|list|revoke`:
// the server's users and API tokens, edited in the database file. Every change
// is written to the audit log as done by "cli".

#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "pickcell/core/errors.hpp"
#include "pickcell/db/access_store.hpp"
#include "pickcell/server/cli_commands.hpp"

namespace pickcell::cli {
namespace {

struct AccessOptions {
  std::string db = "pickcell.db";
  std::string name;
  std::string role;
  std::string password;
  bool password_set = false;
};

/// The password from --password, or one line of stdin (not echoed on a terminal).
std::string password_from(const AccessOptions& o) {
  if (!o.password.empty()) return o.password;
  if (isatty(STDIN_FILENO)) std::cerr << "password: " << std::flush;
  std::string line;
  std::getline(std::cin, line);
  if (line.empty()) throw InvalidInput("no password given (use --password or type it on stdin)");
  return line;
}

void audit(db::AccessStore& access, const std::string& action, const std::string& target) {
  access.audit({0, "", "cli", action, target, "cli", "ok"});
}

template <typename Body>
int guarded(const char* what, Body&& body) {
  try {
    body();
    return 0;
  } catch (const pickcell::Error& e) {
    std::cerr << "pickcell " << what << ": " << e.what() << "\n";
    return kExitBadInput;
  }
}

CLI::App* with_db(CLI::App* command, AccessOptions& o) {
  command->add_option("--db", o.db, "Database file (default pickcell.db)");
  return command;
}

}  // namespace

CommandRunner add_user_command(CLI::App& app) {
  auto o = std::make_shared<AccessOptions>();
  CLI::App* user = app.add_subcommand("user", "Manage the server's users");
  user->require_subcommand(1);
  CLI::App* add = with_db(user->add_subcommand("add", "Add a user"), *o);
  add->add_option("name", o->name, "User name")->required();
  add->add_option("--role", o->role, "viewer, operator, engineer or admin")->required();
  add->add_option("--password", o->password, "Password (else read from stdin)");
  CLI::App* list = with_db(user->add_subcommand("list", "List users"), *o);
  CLI::App* passwd = with_db(user->add_subcommand("passwd", "Set a user's password"), *o);
  passwd->add_option("name", o->name, "User name")->required();
  passwd->add_option("--password", o->password, "Password (else read from stdin)");
  CLI::App* remove = with_db(user->add_subcommand("remove", "Remove a user"), *o);
  remove->add_option("name", o->name, "User name")->required();
  return [o, add, list, passwd, remove] {
    return guarded("user", [&] {
      if (*list) {
        if (!std::filesystem::exists(o->db)) throw IoError(o->db + ": no such database");
        db::AccessStore access(o->db);
        std::printf("%-24s %-10s %-6s %s\n", "user", "role", "locked", "created");
        for (const db::User& u : access.users()) {
          std::printf("%-24s %-10s %-6s %s\n", u.name.c_str(),
                      std::string(db::to_string(u.role)).c_str(), u.locked ? "yes" : "no",
                      u.created_utc.c_str());
        }
        return;
      }
      db::validate_user_name(o->name);
      if (*add) {
        const db::Role role = db::role_from_string(o->role);
        const std::string password = password_from(*o);
        db::AccessStore access(o->db);
        access.add_user(o->name, password, role);
        audit(access, "user add", o->name);
        std::cout << "added " << o->name << " (" << o->role << ")\n";
      } else if (*passwd) {
        const std::string password = password_from(*o);
        db::AccessStore access(o->db);
        access.set_password(o->name, password);
        audit(access, "user passwd", o->name);
        std::cout << "changed the password of " << o->name << "\n";
      } else if (*remove) {
        db::AccessStore access(o->db);
        access.remove_user(o->name);
        audit(access, "user remove", o->name);
        std::cout << "removed " << o->name << "\n";
      }
    });
  };
}

CommandRunner add_token_command(CLI::App& app) {
  auto o = std::make_shared<AccessOptions>();
  CLI::App* token = app.add_subcommand("token", "Manage API tokens (for the MES and scripts)");
  token->require_subcommand(1);
  CLI::App* create = with_db(token->add_subcommand("create", "Create a token; prints it last"), *o);
  create->add_option("--name", o->name, "Token name")->required();
  create->add_option("--role", o->role, "mes, viewer, operator, engineer or admin")->required();
  CLI::App* list = with_db(token->add_subcommand("list", "List tokens"), *o);
  CLI::App* revoke = with_db(token->add_subcommand("revoke", "Revoke a token"), *o);
  revoke->add_option("name", o->name, "Token name")->required();
  return [o, create, list, revoke] {
    return guarded("token", [&] {
      if (*list) {
        if (!std::filesystem::exists(o->db)) throw IoError(o->db + ": no such database");
        db::AccessStore access(o->db);
        std::printf("%-24s %-10s %-26s %s\n", "token", "role", "created", "revoked");
        for (const db::ApiToken& t : access.tokens()) {
          std::printf("%-24s %-10s %-26s %s\n", t.name.c_str(),
                      std::string(db::to_string(t.role)).c_str(), t.created_utc.c_str(),
                      t.revoked_utc.empty() ? "-" : t.revoked_utc.c_str());
        }
      } else if (*create) {
        const db::Role role = db::role_from_string(o->role);
        db::AccessStore access(o->db);
        const auto [info, secret] = access.create_token(o->name, role);
        audit(access, "token create", o->name);
        std::cout << "created token " << info.name << " (" << o->role
                  << "); it is shown only now:\n"
                  << secret << "\n";
      } else if (*revoke) {
        db::AccessStore access(o->db);
        access.revoke_token(o->name);
        audit(access, "token revoke", o->name);
        std::cout << "revoked " << o->name << "\n";
      }
    });
  };
}

}  // namespace pickcell::cli
