" ABPL files
autocmd BufRead,BufNewFile *.abpl setfiletype abpl
