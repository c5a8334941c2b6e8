"""The splinecad validation suite (cross-checks against OpenCASCADE)."""
