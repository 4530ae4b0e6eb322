"""``python -m d2gc``: the same command line as the ``d2gc`` script."""

from d2gc.cli import main

if __name__ == "__main__":
    main()
