// What the cellproj commands share on their command lines and in their
// reports.
#pragma once

#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/error.h"
#include "engine/core/math.h"  // median
#include "engine/io/scene.h"  // MeshChoice

namespace cellproj {

// An integer option's value in [low, high]; InputError (exit 2) naming the
// option otherwise.
inline long parseIntOption(const std::string& command, const std::string& option, const std::string& text,
                           long low, long high) {
  char* end = nullptr;
  const long n = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || n < low || n > high)
    throw InputError(command, "command line", concat(option, " needs ", low, " to ", high));
  return n;
}

// Walks a command's arguments in order (`while (reader.next())`), so that
// every command says the same thing about the same mistake: "OPTION needs
// WHAT", "OPTION needs LOW to HIGH", "unknown option 'X'", "unexpected
// argument 'X'", each an InputError naming the command line (exit 2).
class ArgumentReader {
 public:
  ArgumentReader(std::string command, const std::vector<std::string>& args)
      : command_(std::move(command)), args_(args) {}

  bool next() { return ++at_ < args_.size(); }
  const std::string& arg() const { return args_[at_]; }
  bool is(const char* option) const { return args_[at_] == option; }
  // The argument after the current one, if there is one and it is not an
  // option (optional values such as render's --reference truth).
  const std::string* peekValue() const {
    return at_ + 1 < args_.size() && args_[at_ + 1].rfind("-", 0) != 0 ? &args_[at_ + 1] : nullptr;
  }
  // The current option's value, the next argument.
  std::string value(const char* what) {
    if (at_ + 1 >= args_.size()) fail(concat(arg(), " needs ", what));
    return args_[++at_];
  }
  long integer(const char* what, long low, long high) {
    const std::string option = arg();
    return parseIntOption(command_, option, value(what), low, high);
  }
  // The options of every command that renders a scene: `--set key=value`
  // (an override) and `--device NAME`. True when the current argument was
  // one of them (and its value is read).
  bool sceneOption(std::vector<std::string>* overrides, std::string* device) {
    if (is("--set")) {
      overrides->push_back(value("key=value"));
      return true;
    }
    if (is("--device")) {
      *device = value("a device name");
      return true;
    }
    return false;
  }
  // What a command that opens a mesh file picks of it: `--field NAME` and
  // `--time-step N` (engine/io/scene.h MeshChoice). True when the current
  // argument was one of them.
  bool meshOption(MeshChoice* choice) {
    if (is("--field")) {
      choice->field = value("a field name");
      return true;
    }
    if (is("--time-step")) {
      choice->timeStep = integer("a time step (0 the first, negative from the last)", -(1L << 31), (1L << 31) - 1);
      return true;
    }
    return false;
  }
  // Not an option: the next of the positional arguments, else an unknown
  // option or an unexpected argument.
  void positional(std::string* out) {
    if (arg().rfind("-", 0) == 0) fail(concat("unknown option '", arg(), "'"));
    if (!out->empty()) fail(concat("unexpected argument '", arg(), "'"));
    *out = arg();
  }
  void positionals(std::vector<std::string>* out) {
    if (arg().rfind("-", 0) == 0) fail(concat("unknown option '", arg(), "'"));
    out->push_back(arg());
  }
  [[noreturn]] void fail(const std::string& problem) const { throw InputError(command_, "command line", problem); }

 private:
  std::string command_;
  const std::vector<std::string>& args_;
  size_t at_ = size_t(-1);
};

}  // namespace cellproj
