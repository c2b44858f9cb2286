# deltacast::app
