/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/tile_executor.h>

#include <algorithm>

namespace pcl_consensus {

std::vector<std::uint32_t>
largestFirst(const std::vector<std::size_t>& weights)
{
  std::vector<std::uint32_t> order(weights.size());
  for (std::uint32_t j = 0; j < order.size(); ++j)
    order[j] = j;
  std::stable_sort(
    order.begin(), order.end(),
    [&weights](std::uint32_t a, std::uint32_t b) { return weights[a] > weights[b]; });
  return order;
}

std::vector<int>
balanceLargestFirst(const std::vector<std::size_t>& weights, int parts,
                    std::vector<std::size_t>* loads)
{
  std::vector<int> part(weights.size(), 0);
  if (parts <= 1)
    return part;
  std::vector<std::size_t> own;
  std::vector<std::size_t>& load = loads ? *loads : own;
  load.resize(static_cast<std::size_t>(parts), 0);
  for (const std::uint32_t j : largestFirst(weights)) {
    // The first least-loaded part: a linear scan (parts is a rank count, jobs a few
    // thousand cells at most per class), deterministic on every process.
    const auto least = std::min_element(load.begin(), load.end());
    part[j] = static_cast<int>(least - load.begin());
    *least += weights[j];
  }
  return part;
}

std::vector<std::uint32_t>
LocalTileExecutor::assign(const std::vector<std::size_t>& weights)
{
  return largestFirst(weights);
}

} // namespace pcl_consensus
