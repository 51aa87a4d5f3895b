"""The notrig engine: knows nothing about any particular smell."""
