#pragma once
// What the binding files of cohex._cohex share: each area adds its functions to the module, and
// long calls poll Python's signal handlers (Ctrl-C) between steps with the GIL held.

#include <pybind11/pybind11.h>

#include <chrono>
#include <stdexcept>
#include <string>

namespace cohex::python {

namespace py = pybind11;

void add_data(py::module_& m);
void add_rules(py::module_& m);
void add_eval(py::module_& m);
void add_model(py::module_& m);
void add_datagen(py::module_& m);
void add_explain(py::module_& m);

/// Unlabelled pairs of a premise/hypothesis TSV or JSON Lines `text` (model/pair_io.h's reader)
/// as JSON Lines: premise, hypothesis, and task_id / premise_type where the file has them. In
/// bind_model.cpp, which compiles LibTorch's headers anyway.
std::string text_pairs_jsonl(const std::string& text, const std::string& source);

/// Thrown out of a C++ loop when Python's signal handlers raised (KeyboardInterrupt after
/// Ctrl-C): the Python error stays set, and the binding raises it once it holds the GIL again.
class PythonSignal : public std::runtime_error {
 public:
  PythonSignal() : std::runtime_error("interrupted by a Python signal handler") {}
};

/// A poll for a C++ loop that runs without the GIL: at most every `interval`, takes the GIL and
/// runs Python's signal handlers (PyErr_CheckSignals); throws PythonSignal when one raised.
class SignalPoll {
 public:
  explicit SignalPoll(std::chrono::milliseconds interval = std::chrono::milliseconds(50))
      : interval_(interval), last_(std::chrono::steady_clock::now()) {}
  void operator()() {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < interval_) return;
    last_ = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw PythonSignal();
  }

 private:
  std::chrono::milliseconds interval_;
  std::chrono::steady_clock::time_point last_;
};

/// Runs `f` without the GIL; a PythonSignal out of it becomes the pending Python error
/// (KeyboardInterrupt), raised as such.
template <typename F>
auto without_gil(F&& f) -> decltype(f()) {
  try {
    py::gil_scoped_release release;
    return f();
  } catch (const PythonSignal&) {
    throw py::error_already_set();
  }
}

}  // namespace cohex::python
