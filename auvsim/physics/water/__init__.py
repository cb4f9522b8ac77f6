"""Moving water: the kinds of current (`kinds`, plus `currents.CurrentSpec`), linear waves
(`waves`), gridded fields from NetCDF (`gridded`) and their sum (`field`), evaluated by the
compiled kernel in `layer_kernel`."""
