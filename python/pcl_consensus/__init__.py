# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""Consensus meshing of point clouds: interpolating, manifold, consistently oriented
triangle meshes from scans (NumPy in, NumPy out; Open3D when you use it).

The one call::

    import pcl_consensus
    result = pcl_consensus.mesh(points, normals)          # (N, 3) arrays
    result.faces            # int32 (F, 3), indices into points
    result.report["vertex_coverage"]

Options are the library's option table, the names of pcl_consensus_mesh with
underscores (``--tile-points 20000`` is ``tile_points=20000``); see
``help(pcl_consensus.PipelineOptions)`` and docs/python.md. The classes
(MeshingPipeline, ConsensusReconstruction with the samplers,
TiledConsensusReconstruction) are here for those who compose their own run.
"""

from typing import Any, Callable, Optional, Sequence, Union

from . import _core
from ._core import (
    BallPivotingSampler,
    CancelledError,
    ConsensusReconstruction,
    Mesh,
    MeshingPipeline,
    MeshResult,
    MeshSampler,
    NoMeshError,
    OrganizedGridSampler,
    PipelineOptions,
    ProgressEvent,
    TangentDelaunaySampler,
    TiledConsensusReconstruction,
    mesh_report,
    read_cloud,
    read_mesh,
    set_verbosity,
    write_mesh,
)
from ._open3d import cloud_arrays, to_open3d
from ._progress import resolve_progress

__all__ = [
    "mesh",
    "MeshResult",
    "Mesh",
    "MeshingPipeline",
    "PipelineOptions",
    "ProgressEvent",
    "ConsensusReconstruction",
    "TiledConsensusReconstruction",
    "MeshSampler",
    "BallPivotingSampler",
    "TangentDelaunaySampler",
    "OrganizedGridSampler",
    "NoMeshError",
    "CancelledError",
    "read_cloud",
    "read_mesh",
    "write_mesh",
    "mesh_report",
    "set_verbosity",
]

__version__ = "0.1.0"

# Results become Open3D meshes on request (Open3D is imported only then).
MeshResult.to_open3d = to_open3d
Mesh.to_open3d = to_open3d


def mesh(
    points: Any,
    normals: Any = None,
    *,
    progress: Union[None, bool, Callable[[ProgressEvent], Any]] = None,
    report: str = "full",
    sensor_origin: Optional[Sequence[float]] = None,
    **options: Any,
) -> MeshResult:
    """Meshes a point cloud with the library's pipeline, as pcl_consensus_mesh does.

    points: float32/float64 array (N, 3), or (H, W, 3) for an organized depth frame
    (NaN for invalid pixels), in any memory order; or an open3d.geometry.PointCloud
    (its points and, when it has them, normals). normals: optional, the shape of points;
    missing or invalid ones are estimated. options: the pipeline's option table, e.g.
    method="tiled", tile_points=20000, sampler="bpa", samples=10, threads=2
    (PipelineOptions.names() lists them; help(PipelineOptions) explains them).
    progress: True for a bar (tqdm when installed, else one line on stderr), or a
    callable taking a ProgressEvent. report: "full" (default, as the app's --report),
    "summary" (no face-intersection count, faster) or "none".

    Returns a MeshResult: faces (int32 (F, 3) into points), scores, vertices_used,
    report (dict), vertices/normals as meshed, to_open3d(). The GIL is released while
    meshing; Ctrl-C raises KeyboardInterrupt within about a second. Raises TypeError
    (unknown option, wrong array type), ValueError (bad value or input, with the
    library's message), NoMeshError, MemoryError.
    """
    name = "the input"
    if not _is_array_like(points):
        points, given_normals, name = cloud_arrays(points)
        if normals is None:
            normals = given_normals
    pipeline = MeshingPipeline(report=report, **options)
    callback, finish = resolve_progress(progress)
    try:
        return pipeline.run(
            points, normals, progress=callback, sensor_origin=sensor_origin, name=name
        )
    finally:
        finish()


def _is_array_like(obj: Any) -> bool:
    # NumPy arrays, lists and tuples go straight to the library; anything else may be
    # an Open3D cloud (checked without importing Open3D).
    return hasattr(obj, "__array_interface__") or isinstance(obj, (list, tuple))
