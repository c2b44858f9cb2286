# tests of deltacast::app
