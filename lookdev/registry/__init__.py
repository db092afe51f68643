"""What can be chosen and set, declared once: parameters, structural choices, models, configurations."""
