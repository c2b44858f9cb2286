# tests of deltacast::render
