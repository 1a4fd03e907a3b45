# solver/solid
