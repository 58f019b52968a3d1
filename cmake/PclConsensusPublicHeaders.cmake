# The public, installed API (docs/design.md §2 "Public headers"): everything else is
# internal (src/<layer>/) and never installed. test/consumer checks that the installed
# tree holds exactly these, and compiles each of them on its own with -Werror.
set(PCL_CONSENSUS_PUBLIC_HEADERS
    # core (indices only)
    include/pcl_consensus/triangle.h
    include/pcl_consensus/triangle_votes.h
    include/pcl_consensus/triangle_filter.h
    include/pcl_consensus/manifold_builder.h
    include/pcl_consensus/consensus_extractor.h
    include/pcl_consensus/hole_filler.h
    # samplers
    include/pcl_consensus/mesh_sampler.h
    include/pcl_consensus/guarded_reconstruction.h
    include/pcl_consensus/ball_pivoting.h
    include/pcl_consensus/ball_pivoting_sampler.h
    include/pcl_consensus/tangent_delaunay_sampler.h
    include/pcl_consensus/organized_grid_sampler.h
    include/pcl_consensus/reconstruction_sampler.h
    include/pcl_consensus/mesh_list_sampler.h
    include/pcl_consensus/mesh_matching.h
    # reconstruction
    include/pcl_consensus/consensus_reconstruction.h
    # tiling
    include/pcl_consensus/tiling.h
    include/pcl_consensus/tile_executor.h
    include/pcl_consensus/tiled_consensus_reconstruction.h
    # pipeline
    include/pcl_consensus/pipeline.h
    include/pcl_consensus/pipeline_options.h
    include/pcl_consensus/face_values.h
    # io
    include/pcl_consensus/cloud_io.h
    include/pcl_consensus/packed_points.h
    include/pcl_consensus/atomic_file.h
    # report
    include/pcl_consensus/mesh_report.h
    # shared
    include/pcl_consensus/progress.h)
# Installed with pcl_consensus_mpi only (it includes <mpi.h>).
set(PCL_CONSENSUS_MPI_PUBLIC_HEADERS include/pcl_consensus/mpi_tile_executor.h)
