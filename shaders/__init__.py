"""GLSL sources of splineview, shipped as package data and read through importlib.resources."""
