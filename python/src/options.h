/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * PipelineOptions for Python: the library's option table only (setPipelineOption), the
 * names the app's with underscores (--tile-points is tile_points=), the values their
 * text, the messages the table's.
 */
#pragma once

#include <pcl_consensus/pipeline_options.h>

#include <pybind11/pybind11.h>

#include <string>
#include <utility>
#include <vector>

namespace pcl_consensus {
namespace python {

namespace py = pybind11;

/** \brief The Python spelling of a table name: tile-points -> tile_points. */
std::string pythonName(std::string name);

/** \brief PipelineOptions with what was given (the Python values, in order), so that
 * attributes read back what was set and None for a library default. */
struct Options
{
  PipelineOptions options;
  std::vector<std::pair<std::string, py::object>> given; ///< python name -> value

  /** \brief Sets \a name; TypeError for an unknown name or value type, ValueError (the
   * table's message) for a bad value. None unsets (the library default again). */
  void set(const std::string& name, const py::object& value);
  /** \brief The value given for \a name, None when unset; AttributeError when unknown. */
  py::object get(const std::string& name) const;
  /** \brief validatePipelineOptions(): ValueError with its message. */
  void validate() const;
  /** \brief set() for every item of \a values. */
  void update(const py::dict& values);

private:
  /** \brief options from the library defaults and \a given again (after an unset). */
  void rebuild();
};

/** \brief Binds Options as PipelineOptions. */
void bindOptions(py::module_& m);

} // namespace python
} // namespace pcl_consensus
