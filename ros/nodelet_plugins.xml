<library path="pcl_consensus_nodelet">
  <class name="pcl_consensus/MeshNodelet" type="pcl_consensus::MeshNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Meshes sensor_msgs/PointCloud2 on ~input by consensus meshing; publishes
      ~mesh (pcl_msgs/PolygonMesh), ~shape (shape_msgs/Mesh), ~marker
      (visualization_msgs/Marker) and ~report (std_msgs/String, JSON).</description>
  </class>
</library>
