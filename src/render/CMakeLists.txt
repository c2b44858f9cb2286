# deltacast::render
