"""The linear model at the centred running position: matrices, modes, the linear critical speed."""
