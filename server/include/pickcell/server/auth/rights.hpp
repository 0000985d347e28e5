#pragma once
// What each role may do. A route names the one right it needs.
//
//   right         viewer  mes  operator  engineer  admin
//   read            x      x      x         x        x
//   run_cycles             x      x         x        x    start, select, hold, resume, stop
//   recover                       x         x        x    abort, reset
//   edit_recipes                            x        x
//   administer                                       x    users, tokens, audit

#include <string>

#include "pickcell/db/access_store.hpp"

namespace pickcell::server {

enum class Right { kPublic, kRead, kRunCycles, kRecover, kEditRecipes, kAdminister };

bool role_has(db::Role role, Right right);

/// Who made a request, and with which credential.
struct Principal {
  enum class Via { kSession, kToken };
  std::string name;
  db::Role role = db::Role::kViewer;
  Via via = Via::kToken;
  std::string csrf;  ///< the session's CSRF token (sessions only)
  /// The credential's stored hash (db::secret_hash of the cookie or token),
  /// never the secret: what lets an open stream be checked again later.
  std::string credential_hash;
};

}  // namespace pickcell::server
