# tests of deltacast::mesh_map
