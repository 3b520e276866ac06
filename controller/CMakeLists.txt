# controller/: stationd and its journal
