"""A plugin package that fails to import and holds its own config package (conf/): selecting its
config must say that the plugin cannot be loaded, never that it is unknown."""

import a_dependency_that_is_not_installed  # noqa: F401
