# tests of deltacast::volume
