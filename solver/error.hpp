#pragma once
// Errors that reach the user: InputError (a file, option or parameter the user can correct, naming
// where, what and the fix) and StageError (a stage that could not reach its guarantee). They are
// defined in support/error.hpp, below the engine, so the toolbox's readers throw the same types.
#include "support/error.hpp"

namespace plantdem {

using support::InputError;
using support::StageError;

}  // namespace plantdem
