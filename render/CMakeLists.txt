# Offscreen rendering (OSMesa): filled by the render capability.
