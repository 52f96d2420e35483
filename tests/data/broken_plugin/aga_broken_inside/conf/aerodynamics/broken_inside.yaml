# The config of a plugin whose package cannot be imported
plugin: broken_inside
