# CF NetCDF products (floe export --netcdf, scripts/floe_netcdf.py) of a synthetic run folder:
# opened back with netCDF4 and xarray; checked by the IOOS compliance checker
# of the project venv (.venv, scripts/setup) when it is installed, else skipped.
floe_add_netns_test(netcdf.products COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/netcdf_test.py products TIMEOUT 300)
floe_add_netns_test(netcdf.cf_checker COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/netcdf_test.py cf TIMEOUT 600)
set_tests_properties(netcdf.cf_checker PROPERTIES SKIP_RETURN_CODE 77)
