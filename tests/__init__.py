"""The Python tests of the tree (tests/python); the C++ tests are compiled from the .cpp files."""
