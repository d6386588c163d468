"""Co-simulation jobs of the FlexibleJointPlant and SmcHgoController FMUs (fmpy based)."""
