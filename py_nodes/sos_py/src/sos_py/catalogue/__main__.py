import sys

from sos_py.catalogue import main

sys.exit(main(sys.argv[1:]))
