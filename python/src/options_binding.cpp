/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "options.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>

namespace pcl_consensus {
namespace python {

namespace {

/** An option's value as the table's text: True/False -> on/off, numbers as Python
 * prints them (floats round-trip), sequences comma-joined (radii=[1.0, 2.0]). */
std::string
optionText(const py::handle& value, const std::string& name)
{
  if (py::isinstance<py::bool_>(value))
    return value.cast<bool>() ? "on" : "off";
  if (py::isinstance<py::str>(value))
    return value.cast<std::string>();
  if (py::isinstance<py::float_>(value))
    return py::repr(value);
  if (py::isinstance<py::int_>(value))
    return py::str(value);
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)
      || py::isinstance<py::array>(value)) {
    std::string text;
    for (const py::handle item : value)
      text += (text.empty() ? "" : ",") + optionText(item, name);
    return text;
  }
  // NumPy scalars and other numbers: their float() / int() value.
  const py::module_ numbers = py::module_::import("numbers");
  if (py::isinstance(value, numbers.attr("Integral")))
    return py::str(py::int_(py::reinterpret_borrow<py::object>(value)));
  if (py::isinstance(value, numbers.attr("Real")))
    return py::repr(py::float_(py::reinterpret_borrow<py::object>(value)));
  throw py::type_error("invalid value type " + std::string(py::str(py::type::of(value)))
                       + " for option " + name
                       + " (expected a str, bool, number or list of numbers)");
}

/** The table's name of \a name: normals_policy is "normals" (mesh(points, normals)
 * takes the normals array by that name, so the policy needs another). */
std::string
tableName(const std::string& name)
{
  return name == "normals_policy" || name == "normals-policy" ? "normals" : name;
}

std::string
optionsDoc()
{
  return "The options of MeshingPipeline: the library's option table, the same names\n"
         "and values as pcl_consensus_mesh (--tile-points N is tile_points=N; "
         "True/False\n"
         "are on/off, lists are comma-joined; --normals is normals_policy= in mesh() "
         "and\n"
         "run(), whose normals argument is the array, and either name here). Set them "
         "as\n"
         "keyword arguments, attributes or set(name, value); an attribute reads back\n"
         "what was set, None for the library default. A bad value raises ValueError\n"
         "with the table's message, an unknown name TypeError.\n\n"
         + pipelineOptionsUsage();
}

} // namespace

std::string
pythonName(std::string name)
{
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

void
Options::set(const std::string& name, const py::object& value)
{
  const PipelineOptionSpec* spec = findPipelineOption(tableName(name));
  const std::string shown = pythonName(name);
  if (!spec)
    throw py::type_error("unknown option " + shown);
  const std::string key = pythonName(spec->name);
  auto it = std::find_if(given.begin(), given.end(),
                         [&key](const auto& g) { return g.first == key; });
  if (value.is_none()) {
    if (it != given.end())
      given.erase(it);
    rebuild();
    return;
  }
  std::string error;
  if (!setPipelineOption(options, spec->name, optionText(value, shown), error, shown))
    throw py::value_error(error);
  if (it != given.end())
    it->second = value;
  else
    given.emplace_back(key, value);
}

py::object
Options::get(const std::string& name) const
{
  const PipelineOptionSpec* spec = findPipelineOption(tableName(name));
  if (!spec)
    throw py::attribute_error("unknown option " + pythonName(name));
  const std::string key = pythonName(spec->name);
  for (const auto& g : given)
    if (g.first == key)
      return g.second;
  return py::none();
}

void
Options::validate() const
{
  std::string error;
  if (!validatePipelineOptions(options, false, error))
    throw py::value_error(error);
}

void
Options::rebuild()
{
  options = PipelineOptions{};
  std::string error;
  for (const auto& g : given)
    setPipelineOption(options, g.first, optionText(g.second, g.first), error, g.first);
}

void
Options::update(const py::dict& values)
{
  for (const auto& item : values)
    set(py::str(item.first), py::reinterpret_borrow<py::object>(item.second));
}

void
bindOptions(py::module_& m)
{
  py::class_<Options>(m, "PipelineOptions", optionsDoc().c_str())
    .def(py::init([](const py::kwargs& kw) {
           Options o;
           o.update(kw);
           return o;
         }),
         "PipelineOptions(**options): e.g. PipelineOptions(method='tiled', "
         "tile_points=20000)")
    .def("set", &Options::set, py::arg("name"), py::arg("value"),
         "Sets one option (None: back to the library default).")
    .def("get", &Options::get, py::arg("name"),
         "The value given for option name, None when unset (library default).")
    .def("update", &Options::update, py::arg("options"), "Sets several options.")
    .def("validate", &Options::validate,
         "Checks the combination (e.g. tile_points needs method='tiled'): ValueError "
         "with the library's message.")
    .def(
      "to_dict",
      [](const Options& o) {
        py::dict d;
        for (const auto& g : o.given)
          d[py::str(g.first)] = g.second;
        return d;
      },
      "The options given, {name: value}.")
    .def_static(
      "names",
      [] {
        std::vector<std::string> names;
        for (const PipelineOptionSpec& s : pipelineOptionSpecs())
          names.push_back(pythonName(s.name));
        return names;
      },
      "Every option name, in the table's order.")
    .def_static(
      "help",
      [](const std::string& name) {
        const PipelineOptionSpec* s = findPipelineOption(tableName(name));
        if (!s)
          throw py::type_error("unknown option " + pythonName(name));
        return std::string(s->value) + ": " + s->help;
      },
      py::arg("name"), "The table's help of option name (values, default).")
    .def("__getattr__",
         [](const Options& o, const std::string& name) { return o.get(name); })
    .def("__setattr__", &Options::set)
    .def("__dir__",
         [](const Options&) {
           std::vector<std::string> names
             = {"set", "get", "update", "validate", "to_dict", "names", "help"};
           for (const PipelineOptionSpec& s : pipelineOptionSpecs())
             names.push_back(pythonName(s.name));
           return names;
         })
    .def("__repr__", [](const Options& o) {
      std::string s = "PipelineOptions(";
      for (std::size_t i = 0; i < o.given.size(); ++i)
        s += (i ? ", " : "") + o.given[i].first + "="
             + std::string(py::repr(o.given[i].second));
      return s + ")";
    });
}

} // namespace python
} // namespace pcl_consensus
