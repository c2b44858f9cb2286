# deltacast::composite
