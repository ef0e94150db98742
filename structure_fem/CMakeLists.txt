# structure_fem: filled by the structure issue
