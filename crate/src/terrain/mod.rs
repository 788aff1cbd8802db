//! Terrain: the runway format, built-in terrains, sampler, occlusion sensor.
