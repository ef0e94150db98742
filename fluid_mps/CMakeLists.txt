# fluid_mps: filled by the fluid issue
