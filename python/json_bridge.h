// Python dicts <-> rassl's JSON-line records. A record crosses into Python as
// the dict that Python's json module makes of the line rassl writes, and
// back as the line json.dumps makes of a dict, read by rassl's own strict
// readers: the Python API has the file formats' keys, units and checks
// exactly (shared/spec/interfaces.md), with no second definition of them.
#pragma once

#include <pybind11/pybind11.h>

#include <sstream>
#include <string>

namespace rassl::python {

namespace py = pybind11;

// json.loads(line).
inline py::object LoadsLine(const std::string& line) {
  return py::module_::import("json").attr("loads")(line);
}

// json.dumps(record), one line.
inline std::string DumpsRecord(const py::handle& record) {
  return py::module_::import("json").attr("dumps")(record).cast<std::string>();
}

// The dict of one record as `write(stream, value)` writes it.
template <typename T, typename Writer>
py::object ToDict(const T& value, Writer write) {
  std::ostringstream line;
  write(line, value);
  return LoadsLine(line.str());
}

}  // namespace rassl::python
