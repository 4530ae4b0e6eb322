# a design
# nothing here
