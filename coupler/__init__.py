"""demfoam: coupler package."""
