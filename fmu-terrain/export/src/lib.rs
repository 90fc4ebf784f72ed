//! `Terrain.fmu`'s shared library: the FMI 2.0 exports around [`fmu_terrain::TerrainFmu`].
fmi2_slave::export_fmu!(fmu_terrain::TerrainFmu);
