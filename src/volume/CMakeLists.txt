# deltacast::volume
