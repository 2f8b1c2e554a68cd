# climber.yaml: the climber the body model is scaled to (pipeline/body/_config.py documents each key).
mass_kg: 65.0
height_m: 1.75
sex: male
