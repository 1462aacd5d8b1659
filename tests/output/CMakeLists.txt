# Run files: the plots, drawn by gnuplot started without a shell.
pma_add_test(output_test SOURCES report_test.cpp DEPS pma::output)
