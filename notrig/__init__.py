"""notrig: find trigonometry smells in C, C++, GLSL, HLSL and CUDA and rewrite them."""

__version__ = "0.1.0"
