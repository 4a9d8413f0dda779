"""Small pieces shared by several modules: camera model, configuration, errors."""
