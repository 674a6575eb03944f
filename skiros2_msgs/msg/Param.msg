string param
