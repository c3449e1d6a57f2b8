# End-to-end tests of the sample programs (the module's unit tests live in modules/cacti/test).
