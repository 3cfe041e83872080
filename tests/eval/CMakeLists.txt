# tests for eval/
