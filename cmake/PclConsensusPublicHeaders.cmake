# The public, installed API of pcl_consensus (docs/design.md): the headers a user of the
# library includes. Paths are relative to the repository root. The install rules and the
# API reference (cmake/PclConsensusDoc.cmake) both read this one list; a header not in it
# is internal and is neither installed nor documented.
set(PCL_CONSENSUS_PUBLIC_HEADERS
    include/pcl_consensus/triangle.h
    include/pcl_consensus/triangle_votes.h
    include/pcl_consensus/triangle_filter.h
    include/pcl_consensus/manifold_builder.h
    include/pcl_consensus/consensus_extractor.h
    include/pcl_consensus/mesh_sampler.h
    include/pcl_consensus/ball_pivoting.h
    include/pcl_consensus/ball_pivoting_sampler.h
    include/pcl_consensus/tangent_delaunay_sampler.h
    include/pcl_consensus/organized_grid_sampler.h
    include/pcl_consensus/reconstruction_sampler.h
    include/pcl_consensus/mesh_list_sampler.h
    include/pcl_consensus/mesh_matching.h
    include/pcl_consensus/guarded_reconstruction.h
    include/pcl_consensus/consensus_reconstruction.h
    include/pcl_consensus/tiled_consensus_reconstruction.h
    include/pcl_consensus/tile_executor.h
    include/pcl_consensus/tiling.h
    include/pcl_consensus/mpi_tile_executor.h
    include/pcl_consensus/pipeline.h
    include/pcl_consensus/pipeline_options.h
    include/pcl_consensus/cloud_io.h
    include/pcl_consensus/atomic_file.h
    include/pcl_consensus/mesh_report.h
    include/pcl_consensus/progress.h)
