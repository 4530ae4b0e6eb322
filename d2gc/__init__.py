"""d2gc: design concepts to sewing patterns through checked garment programs."""

__version__ = "0.1.0"
