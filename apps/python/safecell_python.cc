// safecell._safecell: the C++ side of `import safecell` (pybind11). Thin on
// purpose: a run and a sweep write the same folders as `safecell run` and
// `safecell sweep` (the runner's code, not a copy), and a run folder's CSV
// files come back as columns: float64 where every field is a number (an
// empty field, unknown, is NaN; inf stays inf), text otherwise. The Python
// package (safecell/__init__.py) builds the Run and Sweep objects on these.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "runner/run.h"
#include "runner/run_folder.h"
#include "safecell_build_info.h"
#include "scenario/scenario.h"
#include "sweep/sweep.h"
#include "twin/mesh.h"
#include "twin/robot_model.h"
#include "validation/run_reader.h"

namespace py = pybind11;

namespace {

using namespace safecell;

std::vector<scenario::FieldOverride> Overrides(const std::vector<std::string>& sets) {
  std::vector<scenario::FieldOverride> out;
  for (const std::string& s : sets) out.push_back(scenario::ParseOverride(s));
  return out;
}

// Runs `scenario_path` into `out_dir` as `safecell run` does; the figures are
// in out_dir/summary.json.
void Run(const std::string& scenario_path, const std::string& out_dir, const std::vector<std::string>& sets,
         std::optional<std::string> perception, std::optional<std::uint64_t> seed, std::optional<double> duration) {
  runner::RunOptions options;
  options.out_dir = out_dir;
  if (perception) {
    options.perception = scenario::ParsePerceptionMode(*perception);
    if (!options.perception) {
      throw scenario::ScenarioError(scenario_path, {"perception: \"" + *perception +
                                                   "\" is not a perception mode; use \"ideal\" or \"watchers\""});
    }
  }
  options.seed = seed;
  options.duration = duration;
  const auto config = scenario::LoadScenario(scenario_path, Overrides(sets));
  py::gil_scoped_release release;
  runner::RunScenario(config, options);
}

// A sweep as `safecell sweep` runs it (threads); returns its exit status
// (0: every run ran, 1: some run failed; their rows in sweep.csv say why).
int Sweep(const std::string& scenario_path, const std::string& out_dir, int runs, const std::vector<std::string>& vary,
          const std::vector<std::string>& sets, std::optional<std::string> perception, std::uint64_t seed, int jobs,
          std::optional<double> duration, const std::string& design) {
  sweep::SweepSpec spec;
  spec.scenario = scenario_path;
  spec.out_dir = out_dir;
  spec.runs = runs;
  spec.sets = sets;
  spec.perception = std::move(perception);
  spec.seed = seed;
  spec.jobs = jobs;
  spec.duration = duration;
  spec.design = design;
  spec.progress = false;
  if (runs < 1) throw sweep::SweepError("runs must be at least 1 (got " + std::to_string(runs) + ")");
  if (design != "uniform" && design != "lhs") {
    throw sweep::SweepError("design must be \"uniform\" or \"lhs\" (got \"" + design + "\")");
  }
  for (const std::string& v : vary) spec.vary.push_back(sweep::ParseVary(v));
  sweep::CheckSweepLoads(spec);  // a wrong path or type before any run starts
  py::gil_scoped_release release;
  return sweep::RunSweep(spec);
}

// A field as a number, when the whole field is one (strtod: "inf", "-inf",
// "1e-3"); an empty field is NaN (unknown).
bool ParseNumber(const std::string& field, double* v) {
  if (field.empty()) {
    *v = std::nan("");
    return true;
  }
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(field.c_str(), &end);
  return end == field.c_str() + field.size() && errno != ERANGE;
}

// The CSV file's columns in order: (name, numpy float64 array or list of str).
// Raises FileNotFoundError when the file is absent.
py::list ReadColumns(const std::string& path) {
  const validation::CsvTable table = validation::ReadCsv(path);
  if (!table.present) {
    PyErr_SetString(PyExc_FileNotFoundError, ("safecell: cannot read " + path).c_str());
    throw py::error_already_set();
  }
  py::list columns;
  const size_t n = table.rows.size();
  for (size_t c = 0; c < table.header.size(); ++c) {
    const int ci = static_cast<int>(c);
    py::array_t<double> numbers(static_cast<py::ssize_t>(n));
    double* data = numbers.mutable_data();
    bool numeric = true;
    for (size_t r = 0; r < n && numeric; ++r) numeric = ParseNumber(table.Field(r, ci), &data[r]);
    if (numeric) {
      columns.append(py::make_tuple(table.header[c], numbers));
    } else {
      py::list texts;
      for (size_t r = 0; r < n; ++r) texts.append(table.Field(r, ci));
      columns.append(py::make_tuple(table.header[c], texts));
    }
  }
  return columns;
}

}  // namespace

PYBIND11_MODULE(_safecell, m) {
  m.doc() = "safecell's C++ core: runs, sweeps and run folders (use the package `safecell`)";
  m.attr("__version__") = SAFECELL_BUILD_VERSION;
  m.attr("commit") = SAFECELL_BUILD_COMMIT;
  // Bad input (a scenario, a mesh, a URDF, an output folder): ValueError
  // subclasses carrying the message that names the file, the field and the fix.
  static py::exception<scenario::ScenarioError> scenario_error =
      py::register_exception<scenario::ScenarioError>(m, "ScenarioError", PyExc_ValueError);
  py::register_exception<sweep::SweepError>(m, "SweepError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const twin::MeshError& e) {
      PyErr_SetString(scenario_error.ptr(), e.what());
    } catch (const twin::ModelError& e) {
      PyErr_SetString(scenario_error.ptr(), e.what());
    } catch (const runner::OutputFolderError& e) {
      PyErr_SetString(PyExc_FileExistsError, e.what());
    }
  });
  m.def("run", &Run, py::arg("scenario"), py::arg("out"), py::arg("sets"), py::arg("perception"), py::arg("seed"),
        py::arg("duration"), "Runs a scenario into the folder `out` (as `safecell run`).");
  m.def("sweep", &Sweep, py::arg("scenario"), py::arg("out"), py::arg("runs"), py::arg("vary"), py::arg("sets"),
        py::arg("perception"), py::arg("seed"), py::arg("jobs"), py::arg("duration"), py::arg("design"),
        "Runs a sweep into the folder `out` (as `safecell sweep`); returns its exit status.");
  m.def("read_columns", &ReadColumns, py::arg("path"),
        "A CSV file of a run folder as [(name, float64 array | list of str)], in the header's order.");
}
