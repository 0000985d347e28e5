#pragma once
// The exception tree for setup and misuse. Cyclic driver calls return a status
// instead; these are thrown when a caller hands us something we cannot use.

#include <stdexcept>
#include <string>

namespace pickcell {

/// Root of every exception pickcell throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Input data that cannot be used: a malformed recipe, a degenerate cloud.
/// `field` is a JSON pointer ("/gripper/spacing_m") when the problem is one field.
class InvalidInput : public Error {
 public:
  explicit InvalidInput(const std::string& message, std::string field = {})
      : Error(message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// A file or device that could not be read or written.
class IoError : public Error {
 public:
  using Error::Error;
};

/// A thing asked for by id or name that does not exist.
class NotFound : public Error {
 public:
  using Error::Error;
};

/// A call that is not allowed in the current state (misuse of an API).
class StateError : public Error {
 public:
  using Error::Error;
};

/// A recipe for another cell kind than the one attached (its tool or station
/// is not this cell's); the message names both cells.
class RecipeForAnotherCell : public StateError {
 public:
  using StateError::StateError;
};

}  // namespace pickcell
