/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Keyword constructors and word-valued settings of the class bindings: every class
 * takes its properties as keyword arguments, enumerations are option-table words.
 */
#pragma once

#include <pybind11/pybind11.h>

#include <cstddef>
#include <memory>
#include <string>

namespace pcl_consensus {
namespace python {

namespace py = pybind11;

/** \brief Sets every keyword as an attribute of \a self: TypeError for a name the class
 * has no attribute of, as Python's own constructors do. */
inline void
applyKeywords(const py::object& self, const py::kwargs& kw, const char* cls)
{
  const py::object type = py::type::of(self);
  for (const auto& item : kw) {
    const std::string name = py::str(item.first);
    if (name.empty() || name[0] == '_' || !py::hasattr(type, name.c_str()))
      throw py::type_error(std::string(cls) + "() got an unexpected keyword argument '"
                           + name + "'");
    py::setattr(self, item.first, item.second);
  }
}

/** \brief A py::init factory making a T (held by std::shared_ptr) with its keyword
 * settings. */
template <typename T>
auto
keywordInit(const char* cls)
{
  return py::init([cls](const py::kwargs& kw) {
    auto object = std::make_shared<T>();
    if (kw.size() > 0)
      applyKeywords(py::cast(object), kw, cls);
    return object;
  });
}

/** \brief The index of \a value in \a names, else ValueError "invalid value 'x' for
 * what (expected a, b or c)" (the option table's wording). */
template <std::size_t N>
std::size_t
pick(const std::string& value, const char* const (&names)[N], const char* what)
{
  for (std::size_t i = 0; i < N; ++i)
    if (value == names[i])
      return i;
  std::string expected;
  for (std::size_t i = 0; i < N; ++i)
    expected += std::string(i == 0 ? "" : i + 1 == N ? " or " : ", ") + names[i];
  throw py::value_error("invalid value '" + value + "' for " + what + " (expected "
                        + expected + ")");
}

} // namespace python
} // namespace pcl_consensus
