"""demfoam: dem package."""
