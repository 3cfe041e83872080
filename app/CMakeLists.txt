# app: the daasim command line (filled by the app work)
