//! Reports: SVG plots, VTK snapshots and bed pictures (being written).
