// `pickcell user add|list|passwd|set|remove` and `pickcell token create|list|revoke`:
// the server's users and API tokens, edited in the database file. Every change
// is written to the audit log as done by "cli".
// A password is never an argument (every user of the machine sees those in
// ps and /proc): it is typed at a prompt with the terminal's echo off, or
// piped in as one line.

#include <termios.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <optional>

#include "pickcell/core/errors.hpp"
#include "pickcell/db/access_store.hpp"
#include "pickcell/server/cli_commands.hpp"

namespace pickcell::cli {
namespace {

struct AccessOptions {
  std::string db = "pickcell.db";
  std::string name;
  std::string role;
  bool lock = false;
  bool unlock = false;
};

/// The terminal's settings before echo went off, for the signal handler.
termios saved_terminal{};
volatile std::sig_atomic_t terminal_saved = 0;

extern "C" void restore_terminal_and_die(int signal) {
  // Only async-signal-safe calls: put the echo back, then die of the signal.
  if (terminal_saved) tcsetattr(STDIN_FILENO, TCSAFLUSH, &saved_terminal);
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

/// Turns the terminal's echo off for its lifetime. The settings come back on
/// every way out: return, exception (destructor), or Ctrl-C and other fatal
/// signals while it is off (a handler restores them and re-raises).
class EchoOff {
 public:
  EchoOff() {
    if (tcgetattr(STDIN_FILENO, &saved_terminal) != 0) return;
    termios quiet = saved_terminal;
    quiet.c_lflag &= ~static_cast<tcflag_t>(ECHO);
    quiet.c_lflag |= ECHONL;  // the Enter still moves to a new line
    terminal_saved = 1;
    for (int signal : kSignals) {
      struct sigaction action {};
      action.sa_handler = restore_terminal_and_die;
      sigemptyset(&action.sa_mask);
      sigaction(signal, &action, &previous_[index(signal)]);
    }
    active_ = tcsetattr(STDIN_FILENO, TCSAFLUSH, &quiet) == 0;
  }
  ~EchoOff() {
    if (active_) tcsetattr(STDIN_FILENO, TCSAFLUSH, &saved_terminal);
    terminal_saved = 0;
    for (int signal : kSignals) sigaction(signal, &previous_[index(signal)], nullptr);
  }
  EchoOff(const EchoOff&) = delete;
  EchoOff& operator=(const EchoOff&) = delete;

 private:
  static constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};
  static std::size_t index(int signal) {
    for (std::size_t i = 0; i < std::size(kSignals); ++i)
      if (kSignals[i] == signal) return i;
    return 0;
  }
  struct sigaction previous_[std::size(kSignals)]{};
  bool active_ = false;
};

/// One line of stdin without its line end; nothing at end of input.
std::optional<std::string> read_line() {
  std::string line;
  if (!std::getline(std::cin, line)) return std::nullopt;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

constexpr const char* kNoPassword =
    "no password given: type it when asked, or pipe it in as one line "
    "(printf '%s\\n' \"$PW\" | pickcell user ...); --password is gone because "
    "a command line is visible to every user of the machine";

/// The new password: typed twice at a prompt without echo on a terminal, or
/// one line from a pipe or file. Throws InvalidInput (exit 2) for none.
std::string read_new_password() {
  if (!isatty(STDIN_FILENO)) {
    const auto line = read_line();
    if (!line || line->empty()) throw InvalidInput(kNoPassword);
    return *line;
  }
  std::optional<std::string> first;
  std::optional<std::string> again;
  {
    EchoOff echo_off;
    std::cerr << "password: " << std::flush;
    first = read_line();
    if (first && !first->empty()) {
      std::cerr << "again: " << std::flush;
      again = read_line();
    }
  }
  if (!first || first->empty()) throw InvalidInput(kNoPassword);
  if (first != again) throw InvalidInput("the two passwords differ; nothing was changed");
  return *first;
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
  CLI::App* add = with_db(
      user->add_subcommand("add", "Add a user; the password is asked for (or one line of stdin)"),
      *o);
  add->add_option("name", o->name, "User name")->required();
  add->add_option("--role", o->role, "viewer, operator, engineer or admin")->required();
  CLI::App* list = with_db(user->add_subcommand("list", "List users"), *o);
  CLI::App* passwd = with_db(
      user->add_subcommand("passwd", "Set a user's password (asked for, or one line of stdin)"),
      *o);
  passwd->add_option("name", o->name, "User name")->required();
  CLI::App* set = with_db(user->add_subcommand("set", "Change a user's role or lock"), *o);
  set->add_option("name", o->name, "User name")->required();
  set->add_option("--role", o->role, "viewer, operator, engineer or admin");
  CLI::Option* lock = set->add_flag("--lock", o->lock, "Lock the user out");
  set->add_flag("--unlock", o->unlock, "Let the user in again")->excludes(lock);
  CLI::App* remove = with_db(user->add_subcommand("remove", "Remove a user"), *o);
  remove->add_option("name", o->name, "User name")->required();
  return [o, add, list, passwd, set, remove] {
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
        const std::string password = read_new_password();
        db::AccessStore access(o->db);
        access.add_user(o->name, password, role);
        audit(access, "user add", o->name);
        std::cout << "added " << o->name << " (" << o->role << ")\n";
      } else if (*passwd) {
        const std::string password = read_new_password();
        db::AccessStore access(o->db);
        access.set_password(o->name, password);
        audit(access, "user passwd", o->name);
        std::cout << "changed the password of " << o->name << "\n";
      } else if (*set) {
        db::UserUpdate update;
        if (!o->role.empty()) update.role = db::role_from_string(o->role);
        if (o->lock || o->unlock) update.locked = o->lock;
        if (!update.role && !update.locked) throw InvalidInput("give --role, --lock or --unlock");
        db::AccessStore access(o->db);
        // One transaction; refused (exit 2) if it would leave no active admin.
        const db::User changed = access.update_user(o->name, update);
        audit(access, "user set", o->name);
        std::cout << o->name << ": " << db::to_string(changed.role)
                  << (changed.locked ? ", locked" : "") << "\n";
      } else if (*remove) {
        db::AccessStore access(o->db);
        access.remove_user(o->name);  // refused (exit 2) for the last active admin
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
