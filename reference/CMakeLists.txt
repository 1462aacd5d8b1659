# filled as the folder gets content
