#include "pickcell/server/auth/rights.hpp"

namespace pickcell::server {

bool role_has(db::Role role, Right right) {
  using db::Role;
  switch (right) {
    case Right::kPublic:
    case Right::kRead:
      return true;
    case Right::kRunCycles:
      return role != Role::kViewer;
    case Right::kRecover:
      return role == Role::kOperator || role == Role::kEngineer || role == Role::kAdmin;
    case Right::kEditRecipes:
      return role == Role::kEngineer || role == Role::kAdmin;
    case Right::kAdminister:
      return role == Role::kAdmin;
  }
  return false;
}

}  // namespace pickcell::server
