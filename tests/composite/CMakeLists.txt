# tests of deltacast::composite
