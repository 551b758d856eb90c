# model: VGGT, module by module as the official vggt/ package (config, weights, layers, heads).
