# preprocess/ has no code yet: see preprocess/README.md
