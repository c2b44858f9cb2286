# deltacast::mesh_map
